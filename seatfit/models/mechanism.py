"""Kinematics and automatic linearisation: :class:`ModelSpec` -> :class:`LinearModel`.

The equations of motion are never typed in. For every body, point and element the
positions (and angles) are sympy expressions of the coordinates ``q``; they are
differentiated once per model *structure* at the reference configuration ``q*``:

* mass matrix from the kinetic energy, ``M = sum_b m_b J_b^T J_b + I_b a_b a_b^T``
  (``J_b`` the Jacobian of the centre of mass, ``a_b`` that of the angle);
* each spring-damper's linearised deflection ``delta_j = g_j . q + g_u,j u``
  (translational: along its unit direction; torsional: angle of B minus angle of A), so
  ``K = sum_j k_j g_j g_j^T``, ``C = sum_j c_j g_j g_j^T``, ``b_k = -sum_j k_j g_u,j g_j``,
  ``b_c = -sum_j c_j g_u,j g_j``;
* with ``gravity`` (planar): ``K += sum_b m_b g d^2 z_b/dq^2`` (the linearised potential of
  gravity; element preloads are not modelled).

The Jacobians are compiled into one numpy function of the parameters (geometry may
be a parameter too), and assembly for any number of parameter sets is a few batched
products. The base moves by ``u`` along the excitation axis; base points and bodies with
``moves_with: base`` follow it rigidly, ground points stay fixed.

Apparent mass through the base interface uses the momentum balance
``F_base = sum_b m_b a_b - F_ground`` (links to fixed ground, e.g. a steering wheel, do not
pass through the force plate), which is what the seeds' eqs. (7) and (5) state; through a
group of elements it is the force the elements pass into the non-supported end.
"""

from __future__ import annotations

import json
from typing import NamedTuple, Sequence

import numpy as np
import sympy as sp
from sympy.parsing.sympy_parser import parse_expr

from seatfit.errors import ModelError
from seatfit.models.linear import Assembled, LinearModel, Term
from seatfit.models.spec import ModelSpec, load_model

_CACHE: dict[str, "_Derivation"] = {}

_SYMPY_GLOBALS = {
    "Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational, "Symbol": sp.Symbol,
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos,
    "atan": sp.atan, "atan2": sp.atan2, "sqrt": sp.sqrt, "exp": sp.exp, "log": sp.log,
    "radians": lambda x: x * sp.pi / 180, "pi": sp.pi,
}


def build(spec: ModelSpec | str) -> LinearModel:
    """Linearise a model (a spec, catalog name or path); derivation is cached per structure."""
    if not isinstance(spec, ModelSpec):
        spec = load_model(spec)
    key = structure_key(spec)
    derivation = _CACHE.get(key)
    if derivation is None:
        derivation = _CACHE[key] = _Derivation(spec)
    return derivation.linear_model(spec)


def structure_key(spec: ModelSpec) -> str:
    """Everything but parameter values, bounds and units: equal keys share a derivation."""
    data = spec.to_dict()
    for key in ("name", "aliases", "description", "source"):
        data.pop(key, None)
    data["parameters"] = list(data["parameters"])
    return json.dumps(data, sort_keys=True, default=str)


def symbolic_matrices(spec: ModelSpec) -> dict[str, sp.Matrix]:
    """M, C, K, b_k, b_c as sympy matrices in symbols named as the parameters.

    For inspection and for comparing with printed equations (e.g. an appendix of matrix
    entries); numeric evaluation does not go through this function."""
    d = _Derivation(spec, compile_numeric=False)
    n = len(d.q)
    out = {k: sp.zeros(n, n) for k in ("M", "C", "K")}
    out.update(b_k=sp.zeros(n, 1), b_c=sp.zeros(n, 1))
    for b in d.moving:
        jac = d.jac[b.name]
        out["M"] += d.param(b.mass) * jac.T * jac
        if b.angle is not None:
            out["M"] += d.param(b.inertia) * d.ang[b.name].T * d.ang[b.name]
    for e in d.spec.elements:
        g, gu = d.symbolic_deflection(e)
        for key, coef in (("K", e.k), ("C", e.c)):
            value = d.param(coef)
            out[key] += value * g * g.T
            out["b_" + key.lower()] += -value * gu * g
    if d.gravity is not None:
        for b in d.moving:
            out["K"] += d.param(b.mass) * d.gravity * d.hess[b.name]
    named = {sym: sp.Symbol(name, real=True) for name, sym in d.pmap.items()}
    return {k: sp.simplify(v.subs(named)) for k, v in out.items()}


class _Registry:
    """Collects sympy expressions of the parameters; evaluates them all in one call."""

    def __init__(self, psyms: Sequence[sp.Symbol]):
        self.psyms = list(psyms)
        self.exprs: list[sp.Expr] = []

    def add(self, value, vector: bool = False) -> tuple[int, int, tuple[int, ...]]:
        """Register a scalar, a matrix (shape kept) or, with ``vector``, a flat vector.
        Returns the handle (start, size, shape)."""
        start = len(self.exprs)
        if isinstance(value, (sp.Expr, int, float)):
            self.exprs.append(sp.sympify(value))
            return start, 1, ()
        matrix = sp.Matrix(value)
        self.exprs.extend(sp.sympify(v) for v in matrix)
        return start, len(matrix), ((len(matrix),) if vector else matrix.shape)

    @staticmethod
    def index(handles, shape: tuple[int, ...] | None = None) -> np.ndarray:
        """Column indices of the values of one handle (its shape), or of a list of handles
        of one ``shape`` (``(len(handles), *shape)``): ``evaluate(P)[:, index]`` gathers
        them in one take."""
        if isinstance(handles, tuple):
            start, size, shape = handles
            return np.arange(start, start + size).reshape(shape)
        return np.array([np.arange(h[0], h[0] + h[1]) for h in handles],
                        dtype=np.intp).reshape((len(handles), *shape))

    def compile(self) -> None:
        index = {s: i for i, s in enumerate(self.psyms)}
        const_idx, const_val, copy_idx, copy_col, func_idx, func_exprs = [], [], [], [], [], []
        for i, e in enumerate(self.exprs):
            if not e.free_symbols:
                const_idx.append(i)
                const_val.append(float(e))
            elif e in index:
                copy_idx.append(i)
                copy_col.append(index[e])
            else:
                func_idx.append(i)
                func_exprs.append(e)
        self.const_idx, self.const_val = np.array(const_idx, np.intp), np.array(const_val)
        self.copy_idx, self.copy_col = np.array(copy_idx, np.intp), np.array(copy_col, np.intp)
        self.func_idx = np.array(func_idx, np.intp)
        self.func = sp.lambdify(self.psyms, func_exprs, modules="numpy", cse=True) \
            if func_exprs else None
        self.size = len(self.exprs)

    def evaluate(self, params: np.ndarray) -> np.ndarray:
        """All registered expressions for (n_sets, n_par) parameters: (n_sets, size)."""
        n_sets = params.shape[0]
        out = np.empty((n_sets, self.size))
        out[:, self.const_idx] = self.const_val
        out[:, self.copy_idx] = params[:, self.copy_col]
        if self.func is not None:
            with np.errstate(all="ignore"):
                values = self.func(*params.T)
            # every compiled expression holds a parameter, so each value is (n_sets,)
            out[:, self.func_idx] = np.asarray(values, dtype=float).T
        return out


class _Derivation:
    """Symbolic kinematics of one model structure, compiled for numeric assembly."""

    def __init__(self, spec: ModelSpec, compile_numeric: bool = True):
        self.spec = spec
        self.where = spec.where or f"<model {spec.name}>"
        self.param_names = tuple(spec.parameters)
        self.psyms = [sp.Symbol(f"_p{i}", real=True) for i in range(len(self.param_names))]
        self.pmap = dict(zip(self.param_names, self.psyms))
        self.q = [sp.Symbol(f"_q{i}", real=True) for i in range(len(spec.coordinates))]
        self.qmap = {c.name: s for c, s in zip(spec.coordinates, self.q)}
        self.ref = {s: self.expr(c.reference) for c, s in zip(spec.coordinates, self.q)}
        self.dim = 2 if spec.planar else 1
        if spec.planar:
            self.e_base = np.array([1.0, 0.0]) if spec.excitation == "x" else np.array([0.0, 1.0])
        else:
            self.e_base = np.array([1.0])
        self.gravity = self.param(spec.gravity) if spec.gravity is not None else None
        self.moving = [b for b in spec.bodies.values() if b.moves_with is None]
        self.rigid = [b for b in spec.bodies.values() if b.moves_with is not None]
        self.jac, self.ang, self.hess, self.pos = {}, {}, {}, {}
        self.on_base, self.on_ground = {"base"}, {"ground"}
        for node in ("base", "ground"):
            self._kinematics(node, sp.zeros(self.dim, 1), sp.Integer(0))
        for b in spec.bodies.values():
            self._body(b)
        for p in spec.points.values():
            r = sp.Matrix([self.expr(p.x), self.expr(p.z)])
            if p.on == "base":
                self.on_base.add(p.name)
            elif p.on == "ground":
                self.on_ground.add(p.name)
            self._kinematics(p.name, r, None)
        if compile_numeric:
            self._compile()

    # ---- symbolic ---------------------------------------------------------------
    def expr(self, text) -> sp.Expr:
        return parse_expr(str(text), local_dict={**self.pmap, **self.qmap},
                          global_dict=dict(_SYMPY_GLOBALS))

    def param(self, value) -> sp.Expr:
        return sp.Integer(0) if value is None else self.expr(value)

    def _body(self, b) -> None:
        if b.moves_with is not None:
            self.on_base.add(b.name)
            self._kinematics(b.name, sp.zeros(self.dim, 1), sp.Integer(0))
            return
        if self.spec.planar:
            r = sp.Matrix([self.expr(b.x), self.expr(b.z)])
            angle = self.expr(b.angle) if b.angle is not None else None
        else:
            r = sp.Matrix([self.qmap[b.position]])
            angle = None
        self._kinematics(b.name, r, angle)
        if self.spec.planar:
            self.hess[b.name] = sp.hessian(r[1], self.q).subs(self.ref)

    def _kinematics(self, node: str, r: sp.Matrix, angle) -> None:
        q = sp.Matrix(self.q)
        self.pos[node] = r.subs(self.ref)
        self.jac[node] = r.jacobian(q).subs(self.ref) if self.q else sp.zeros(self.dim, 0)
        if angle is not None:
            self.ang[node] = sp.Matrix([angle]).jacobian(q).subs(self.ref)

    def ju(self, node: str) -> np.ndarray:
        """Displacement of a node per unit base displacement (constant)."""
        return self.e_base if node in self.on_base else np.zeros(self.dim)

    def direction(self, e) -> sp.Matrix:
        if not self.spec.planar:
            return sp.Matrix([1])
        if e.direction is not None:
            return sp.Matrix([self.expr(d) for d in e.direction])
        return self.pos[e.between[1]] - self.pos[e.between[0]]

    def symbolic_deflection(self, e):
        a, b = e.between
        if e.type == "torsional_spring_damper":
            g = (self.ang.get(b, sp.zeros(1, len(self.q))) -
                 self.ang.get(a, sp.zeros(1, len(self.q)))).T
            return g, sp.Integer(0)
        d = self.direction(e)
        n = d / sp.sqrt((d.T * d)[0])
        g = ((self.jac[b] - self.jac[a]).T * n)
        gu = (n.T * sp.Matrix(self.ju(b) - self.ju(a)))[0]
        return g, gu

    # ---- numeric ----------------------------------------------------------------
    def _compile(self) -> None:
        reg = self.reg = _Registry(self.psyms)
        self.h_body = {}
        for b in self.moving:
            h = {"m": reg.add(self.param(b.mass)), "J": reg.add(self.jac[b.name])}
            if b.angle is not None:
                h["I"] = reg.add(self.param(b.inertia))
                h["a"] = reg.add(self.ang[b.name], vector=True)
            if self.gravity is not None:
                h["H"] = reg.add(self.hess[b.name])
            self.h_body[b.name] = h
        self.h_rigid = {b.name: reg.add(self.param(b.mass)) for b in self.rigid}
        self.h_gravity = reg.add(self.gravity) if self.gravity is not None else None
        self.h_elem = []
        for e in self.spec.elements:
            h = {"k": reg.add(self.param(e.k)), "c": reg.add(self.param(e.c)),
                 "eta": reg.add(self.param(e.eta))}
            a, b = e.between
            if e.type == "torsional_spring_damper":
                zero = sp.zeros(1, len(self.q))
                h["g"] = reg.add(self.ang.get(b, zero) - self.ang.get(a, zero), vector=True)
            else:
                h["d"] = reg.add(self.direction(e), vector=True)
                h["dJ"] = reg.add(self.jac[b] - self.jac[a])
                h["JA"], h["JB"] = reg.add(self.jac[a]), reg.add(self.jac[b])
            self.h_elem.append(h)
        self.h_out = {}
        for o in self.spec.outputs.values():
            h = {}
            if o.delay is not None:
                h["tau"] = reg.add(self.expr(o.delay))
            if isinstance(o.direction, tuple):
                h["e"] = reg.add([self.expr(v) for v in o.direction], vector=True)
            for field in ("body", "point", "reference"):
                node = getattr(o, field)
                if node is not None:
                    h[node] = reg.add(self.jac[node])
                    if field == "body" and o.direction == "rotation":
                        h["a"] = reg.add(self.ang[node], vector=True)
            self.h_out[o.name] = h
        reg.compile()
        self._gather_plan()

    def _gather_plan(self) -> None:
        """Index arrays into the registry's values and the constant parts of assembly, made
        once per structure, so that :meth:`assemble` is a few takes and batched products."""
        index, n, dim = self.reg.index, len(self.q), self.dim
        bodies = list(self.h_body.values())
        rotating = [h for h in bodies if "I" in h]
        self.i_mass = index([h["m"] for h in bodies], ())                   # (B,)
        self.i_jac = index([h["J"] for h in bodies], (dim, n))              # (B, dim, n)
        self.i_inertia = index([h["I"] for h in rotating], ())             # (R,)
        self.i_angle = index([h["a"] for h in rotating], (n,))             # (R, n)
        # the mass matrix adds body by body, translation then rotation: the order of the
        # terms [translations of B bodies, rotations of R bodies]
        order, r = [], 0
        for i, h in enumerate(bodies):
            order.append(i)
            if "I" in h:
                order.append(len(bodies) + r)
                r += 1
        self.mass_order = np.array(order, dtype=np.intp)
        self.i_rigid = index(list(self.h_rigid.values()), ())              # (n_rigid,)
        elems = self.h_elem
        self.i_k, self.i_c, self.i_eta = (index([h[key] for h in elems], ())
                                          for key in ("k", "c", "eta"))  # (E,)
        self.torsional = np.array([j for j, h in enumerate(elems) if "g" in h], np.intp)
        self.translational = np.array([j for j, h in enumerate(elems) if "g" not in h],
                                      np.intp)
        trans = [elems[j] for j in self.translational]
        self.i_g = index([elems[j]["g"] for j in self.torsional], (n,))    # (E_t, n)
        self.i_dir = index([h["d"] for h in trans], (dim,))                # (E_s, dim)
        self.i_djac = index([h["dJ"] for h in trans], (dim, n))            # (E_s, dim, n)
        # base displacement of end B minus end A per unit u (each row 0 or +-e_base)
        self.ju_diff = np.array([self.ju(self.spec.elements[j].between[1]) -
                                 self.ju(self.spec.elements[j].between[0])
                                 for j in self.translational]).reshape(len(trans), dim)
        self.unit_row = {int(j): r for r, j in enumerate(self.translational)}
        self.out_plan = {o.name: self._output_plan(o) for o in self.spec.outputs.values()}

    def _output_plan(self, o) -> dict:
        """What one output's terms need, resolved from its spec once (see _output_terms)."""
        keys = {e.key: j for j, e in enumerate(self.spec.elements)}
        handles = self.h_out[o.name]
        plan: dict = {"tau": handles.get("tau")}
        if not self.spec.planar:
            plan["axis"] = np.ones((1, 1))
        elif isinstance(o.direction, tuple):
            plan["axis"] = None                  # a direction of the parameters, per set
        else:
            plan["axis"] = np.array([{"x": [1.0, 0.0], "z": [0.0, 1.0]}.get(
                o.direction, self.e_base)], dtype=float)
        if o.across is not None:
            plan["across"] = keys[o.across]
        if o.kind == "apparent_mass" and o.elements is None:
            # links to fixed ground: sigma = +1 when end B is on the ground
            plan["ground"] = [(self.unit_row[j], j, 1.0 if e.between[1] in self.on_ground
                               else -1.0)
                              for j, e in enumerate(self.spec.elements)
                              if j in self.unit_row and
                              any(x in self.on_ground for x in e.between)]
        elif o.kind == "apparent_mass":
            # force passed by a group of elements into the non-supported end
            support = self.on_base | self.on_ground
            group = [keys[key] for key in o.elements]
            ends = [self.spec.elements[j].between for j in group]
            plan["group"] = np.array(group, dtype=np.intp)
            plan["group_rows"] = np.array([self.unit_row[j] for j in group], dtype=np.intp)
            plan["group_sign"] = np.array([1.0 if (b in support and a not in support)
                                           else -1.0 for a, b in ends])
        return plan

    def linear_model(self, spec: ModelSpec) -> LinearModel:
        kinds = {o.name: o.kind for o in spec.outputs.values()}
        units = {o.name: _output_units(spec, o) for o in spec.outputs.values()}
        labels = []
        for c in spec.coordinates:
            owner = [b.name for b in spec.bodies.values() if b.position == c.name]
            labels.append(owner[0] if owner else c.name)
        return LinearModel(name=spec.name, spec=spec, param_names=self.param_names,
                           coordinate_names=spec.coordinate_names, output_kinds=kinds,
                           output_units=units, assemble=self.assemble,
                           uncoupled_labels=labels)

    def assemble(self, params: np.ndarray, outputs: Sequence[str]) -> Assembled:
        """Numeric M, C, K, b_k, b_c and output terms for (n_sets, n_par) parameters."""
        vals = self.reg.evaluate(params)
        n_sets, n = params.shape[0], len(self.q)
        mass, jac = vals[:, self.i_mass], vals[:, self.i_jac]          # (S, B), (S, B, d, n)
        angle = vals[:, self.i_angle]                                    # (S, R, n)
        terms = np.concatenate([
            mass[:, :, None, None] * np.einsum("sbdi,sbdj->sbij", jac, jac),
            vals[:, self.i_inertia][:, :, None, None] * angle[:, :, :, None]
            * angle[:, :, None, :]], axis=1)[:, self.mass_order]
        m = _ordered_sum(terms)                  # body by body, translation then rotation
        kv, cv, eta = vals[:, self.i_k], vals[:, self.i_c], vals[:, self.i_eta]   # (S, E)
        g = np.zeros((n_sets, len(self.h_elem), n))
        gu = np.zeros((n_sets, len(self.h_elem)))
        g[:, self.torsional] = vals[:, self.i_g]
        unit = self._unit(vals[:, self.i_dir])                           # (S, E_s, d)
        g[:, self.translational] = np.einsum("sed,sedn->sen", unit, vals[:, self.i_djac])
        gu[:, self.translational] = np.einsum("sed,ed->se", unit, self.ju_diff)
        if np.any(eta != 0):        # hysteretic damping: complex stiffness k (1 + j eta)
            kv = kv * (1.0 + 1j * eta)
        k_mat = np.einsum("se,sei,sej->sij", kv, g, g)
        c_mat = np.einsum("se,sei,sej->sij", cv, g, g)
        if self.h_gravity is not None:
            grav = vals[:, self.reg.index(self.h_gravity)]
            for h in self.h_body.values():
                k_mat += (vals[:, self.reg.index(h["m"])] * grav)[:, None, None] * \
                    vals[:, self.reg.index(h["H"])]
        b_k = 0.0 - np.einsum("se,se,sen->sn", kv, gu, g)
        b_c = 0.0 - np.einsum("se,se,sen->sn", cv, gu, g)
        parts = _Parts(vals, mass, jac, kv, cv, g, gu, unit)
        grouped = [name for name in outputs if "group" in self.out_plan[name]]
        terms = self._group_terms(grouped, parts)
        terms.update({name: self._output_terms(self.spec.outputs[name], parts)
                      for name in outputs if name not in terms})
        delays = {name: vals[:, self.out_plan[name]["tau"][0]] for name in outputs
                  if self.out_plan[name]["tau"] is not None}
        return Assembled(m, c_mat, k_mat, b_k, b_c, terms, delays)

    def _unit(self, vec: np.ndarray, what: Sequence[str] | None = None) -> np.ndarray:
        """Unit vectors of (S, E, d) directions; a zero or undefined one is a ModelError
        naming ``what[e]`` (default: the translational element)."""
        norm = np.sqrt(np.einsum("sed,sed->se", vec, vec))
        bad = ~(np.isfinite(norm) & (norm > 0)).all(axis=0)
        if bad.any():
            e = int(np.flatnonzero(bad)[0])
            if what is None:
                j = int(self.translational[e])
                name = f"elements[{j}] ({self.spec.elements[j].key})"
            else:
                name = what[e]
            raise ModelError(f"{self.where}: {name}: zero or undefined direction at the "
                             f"reference configuration")
        return vec / norm[:, :, None]

    def _axis(self, o, parts: "_Parts") -> np.ndarray:
        """The output's measuring axis: (1, d) constant, or (S, d) for a direction of the
        parameters."""
        axis = self.out_plan[o.name]["axis"]
        if axis is not None:
            return axis
        vec = parts.vals[:, self.reg.index(self.h_out[o.name]["e"])]
        return self._unit(vec[:, None, :], [f"outputs.{o.name}.direction"])[:, 0]

    def _along(self, jac: np.ndarray, axis: np.ndarray, node: str) -> Term:
        """The acceleration of a node along ``axis`` per unit base acceleration."""
        return (0, np.einsum("sd,sdn->sn", axis, jac),
                np.zeros(jac.shape[0]) + axis @ self.ju(node))

    def _output_terms(self, o, parts: "_Parts"):
        """Numerator and denominator terms (power, c, d) of one output (see linear.py).

        ``axis`` is (1, d) or (S, d) (einsum broadcasts the 1); ``along`` projects a
        node's Jacobian on it."""
        n_sets, n = parts.vals.shape[0], len(self.q)
        plan, handles = self.out_plan[o.name], self.h_out[o.name]

        def jac_of(handle):
            return parts.vals[:, self.reg.index(handle)]

        along = self._along

        if o.kind == "deflection":     # stretch g.q + gu.u per unit base acceleration
            j = plan["across"]
            return [(-2, parts.g[:, j], parts.gu[:, j])], None
        if o.kind == "transmissibility" and o.across is not None:
            j = plan["across"]
            a, b = self.spec.elements[j].between
            h, axis = self.h_elem[j], parts.unit[:, self.unit_row[j]]
            return ([along(jac_of(h["JB"]), axis, b)], [along(jac_of(h["JA"]), axis, a)])
        if o.kind == "transmissibility" and o.direction == "rotation":
            return [(0, jac_of(handles["a"]), np.zeros(n_sets))], None
        axis = self._axis(o, parts)
        den = [along(jac_of(handles[o.reference]), axis, o.reference)] if o.reference else None
        if o.kind == "transmissibility":
            node = o.body or o.point
            return [along(jac_of(handles[node]), axis, node)], den
        kv, cv, g = parts.kv, parts.cv, parts.g
        # base interface: momentum balance (a group of elements: _group_terms)
        c0 = _ordered_sum(parts.mass[:, :, None] * np.einsum("sd,sbdn->sbn", axis, parts.jac))
        d0 = _ordered_sum(parts.vals[:, self.i_rigid] * (axis @ self.e_base)[:, None])
        c2, c1 = np.zeros((n_sets, n), kv.dtype), np.zeros((n_sets, n))
        for row, j, sigma in plan["ground"]:
            # force of a ground link on the system: +T n on end A, -T n on end B
            t = -sigma * np.einsum("sd,sd->s", parts.unit[:, row], axis)
            c2 += (t * kv[:, j])[:, None] * g[:, j]
            c1 += (t * cv[:, j])[:, None] * g[:, j]
        return [(0, c0, d0), (-1, c1, np.zeros(n_sets)),
                (-2, c2, np.zeros(n_sets, kv.dtype))], den

    def _group_terms(self, names: Sequence[str], parts: "_Parts") -> dict:
        """Terms of apparent masses through groups of elements, all ``names`` at once.

        Each element e of an output's group passes the force ``t_e (k_e delta_e + c_e
        delta_e')`` along the output axis, ``t_e = sign_e (n_e . axis)`` (sign +1 when its
        end B is the supported one), so ``c2 = sum_e t_e k_e g_e``, ``d2 = sum_e t_e k_e
        gu_e`` and likewise c1, d1 with c_e; the sums run over each group in its order."""
        out, n = {}, len(self.q)
        if not names:
            return out
        plans = [self.out_plan[name] for name in names]
        t = np.concatenate([p["group_sign"] * np.einsum(
            "sed,sd->se", parts.unit[:, p["group_rows"]], self._axis(self.spec.outputs[name],
                                                                     parts))
            for name, p in zip(names, plans)], axis=1)                    # (S, G)
        cols = np.concatenate([p["group"] for p in plans])
        sizes = np.array([p["group"].size for p in plans])
        g, gu = parts.g[:, cols], parts.gu[:, cols]
        sums = []
        for coef in (parts.kv[:, cols], parts.cv[:, cols]):
            tc = t * coef
            both = _group_sums(np.concatenate([tc[:, :, None] * g, (tc * gu)[:, :, None]],
                                              axis=2), sizes)
            sums.append((both[:, :, :n], both[:, :, n]))
        (c2, d2), (c1, d1) = sums
        for i, name in enumerate(names):
            o = self.spec.outputs[name]
            den = [self._along(parts.vals[:, self.reg.index(self.h_out[name][o.reference])],
                               self._axis(o, parts), o.reference)] if o.reference else None
            out[name] = [(-1, c1[:, i], d1[:, i]), (-2, c2[:, i], d2[:, i])], den
        return out


def _ordered_sum(x: np.ndarray, axis: int = 1) -> np.ndarray:
    """Sum over ``axis`` added from 0 member by member in order: the bits of the loop
    ``out += x[k]``, which numpy's reductions (pairwise summation) do not promise."""
    members = x.swapaxes(0, axis)           # members first; the other axes 0 <-> axis-1
    out = np.zeros(members.shape[1:], x.dtype)
    for member in members:
        out += member
    return out.swapaxes(0, axis - 1)


def _group_sums(x: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """:func:`_ordered_sum` over consecutive groups of axis 1, ``sizes`` long each:
    (S, sum(sizes), m) -> (S, len(sizes), m)."""
    n_sets, total, m = x.shape
    member = np.arange(int(sizes.max(initial=0)))
    starts = np.cumsum(sizes) - sizes
    # member k of group i, or the zero row appended at index `total` where i has fewer
    take = np.where(member[None, :] < sizes[:, None], starts[:, None] + member, total)
    padded = np.concatenate([x, np.zeros((n_sets, 1, m), x.dtype)], axis=1)[:, take]
    return _ordered_sum(padded, axis=2)


class _Parts(NamedTuple):
    """Per-call arrays of :meth:`_Derivation.assemble` that the output terms use."""

    vals: np.ndarray        # (S, size) registry values
    mass: np.ndarray        # (S, B) masses of the moving bodies
    jac: np.ndarray         # (S, B, d, n) their centre-of-mass Jacobians
    kv: np.ndarray          # (S, E) stiffnesses (complex with hysteretic damping)
    cv: np.ndarray          # (S, E) dampings
    g: np.ndarray           # (S, E, n) deflection per coordinate
    gu: np.ndarray          # (S, E) deflection per unit base displacement
    unit: np.ndarray        # (S, E_s, d) unit directions of the translational elements


def _output_units(spec: ModelSpec, o) -> str:
    """Units of an output's FRF (its input is the base acceleration, m/s^2)."""
    if o.kind == "apparent_mass":
        return "kg"
    if o.kind == "deflection":
        torsional = spec.element(o.across).type == "torsional_spring_damper"
        return "rad s^2/m" if torsional else "s^2"
    return "rad/m" if o.direction == "rotation" else "1"
