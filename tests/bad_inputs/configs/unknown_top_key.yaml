about: a misspelt top-level key
edit:
- config:
    estimat: {}
run: [estimate, '{config}']
exit: 1
message: 'estimat: unknown key (did you mean ''estimate''?)'
