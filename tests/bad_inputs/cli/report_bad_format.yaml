about: report --format pdf (click usage error)
base: estimated
run: [report, '{config}', --format, pdf]
exit: 2
message: expected a comma-separated list of
