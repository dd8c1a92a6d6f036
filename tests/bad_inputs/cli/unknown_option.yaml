about: an option estimate does not have (click usage error)
run: [estimate, '{config}', --frobnicate]
exit: 2
message: No such option
