about: report --fit with --all (click usage error)
base: estimated
run: [report, '{config}', --fit, '001', --all]
exit: 2
message: --fit and --all exclude each other
