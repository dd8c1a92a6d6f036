about: estimate into a store of another study without --force
base: estimated
edit:
- config: {study: other-study}
run: [estimate, '{config}']
exit: 1
message: holds study 'test-study', not 'other-study'; use --force
