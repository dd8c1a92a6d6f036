about: model.effects names an effect that does not exist
base: estimated
edit:
- config:
    model.effects:
    - {effect: attached_mas, at: base}
run: [fit, '{config}']
exit: 1
message: unknown effect 'attached_mas'
