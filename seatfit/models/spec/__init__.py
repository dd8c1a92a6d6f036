"""The model description: a lumped-parameter model as data (DESIGN.md section 3).

A model is a YAML mapping; ``seatfit/models/catalog/README.md`` documents the format
in full. In short::

    name: lateral-3dof-B            # catalog name; `aliases: [...]` adds short names
    direction: y                    # a 1-D chain along y (x | y | z) ...
    # plane: xz                     # ... or a planar rigid-body model in the x-z plane,
    # excitation: z                 #     base excitation along x or z (default z)
    coordinates: [y1, y2, y3]       # absolute displacements (planar: name -> {reference, units})
    bodies:
      frame: {mass: m_f, moves_with: base}
      m1: {mass: m1, position: y1}  # planar: {mass, inertia, x: expr, z: expr, angle: expr}
    points: {}                      # planar: {x: expr, z: expr, on: base | ground} (omit `on`:
                                    #          the point moves with the coordinates)
    elements:
      - {type: spring_damper, between: [base, m1], k: k1, c: c1}
      # - {..., k: k1, kn: kn1}       # kn (N/m^2): force k d - kn d|d| + c d' in the time
      #                               # domain (seatfit.simulate); FRFs use k (at d = 0)
      # - {type: torsional_spring_damper, between: [trunk, thigh], k: kt2, c: ct2}
    outputs:
      am: {kind: apparent_mass, interface: base}
      T1: {kind: transmissibility, body: m1}
    parameters:
      m1: {value: 48.3, bounds: [0, 120], units: kg}

`extends: other-model` starts from another model; mappings (bodies, points, outputs,
parameters) merge by key (``null`` deletes), an element replaces the parent element of
the same key, and ``remove: {elements: [...], coordinates: [...]}`` drops list entries.

A :class:`ModelSpec` is an immutable value. :meth:`ModelSpec.extend`,
:meth:`ModelSpec.remove`, :meth:`ModelSpec.replace_element` and
:meth:`ModelSpec.with_values` return new, fully validated specs; :meth:`ModelSpec.to_yaml`
writes one back. Every problem found is reported at once in one :class:`ModelError` line
that names the model file and key.

Modules: ``types`` (the spec types), ``sections`` (reading each section), ``parse``
(:func:`spec_from_dict`: names and references), ``load`` (catalog, files, ``extends``).
"""

from .load import CATALOG_DIR, catalog_names, load_model
from .parse import spec_from_dict
from .types import ModelSpec

__all__ = ["CATALOG_DIR", "ModelSpec", "catalog_names", "load_model", "spec_from_dict"]
