about: a negative plate mass
edit:
- config: {estimate.quantities.0.plate_mass_kg: -3}
run: [estimate, '{config}']
exit: 1
message: 'estimate.quantities[am].plate_mass_kg: must be >= 0 kg, got -3'
