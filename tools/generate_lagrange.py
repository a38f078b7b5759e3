"""Generate ``src/upu3/dynamics/_lagrange_generated.py``: Lagrange's equations by SymPy.

    python tools/generate_lagrange.py          # rewrite the generated module
    python tools/generate_lagrange.py --check  # exit 1 if it is out of date

Everything the Lagrange solver needs is derived here from the Lagrangian as
the paper writes it (eqs. 18, 22, 23), with the gravity sign of the project's
conventions (docs/theory.md#energy-balance); no derivative is expanded by hand:

* ``E_k = d/dt(dL/dqdot_k) - dL/dq_k`` for the platform (q1..q3) and for one leg
  (its phi10, phi21, lambda32); the three legs share the expressions and
  differ only in their constants (eq. 19, left-hand side);
* the position of A4 through a leg, ``A4 - A1``, in the frame of the base joint
  at ``phi10 = 0`` (eq. 2), its Jacobian (the leg's columns of the constraint
  matrix ``c_sk`` of eq. 21, connectivity of eq. 5) and the quadratic velocity
  term ``d/dt(Jacobian) qdot`` of the constraint at acceleration level;
* the mechanical energy of a leg (kinetic + potential), for the energy check;
* the rates of linear momentum and of angular momentum about A1 of the
  cylinder and the piston, in the base-joint frame, for the joint reactions.

The generated module imports only NumPy; importing upu3 never runs SymPy.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

OUTPUT = (
    Path(__file__).resolve().parents[1] / "src" / "upu3" / "dynamics" / "_lagrange_generated.py"
)

t = sp.Symbol("t")

# Generalized coordinates of one leg (eq. 18) as functions of time, and plain symbols
# that replace them, their rates and accelerations in the generated code.
LEG_NAMES = ("phi10", "phi21", "lambda32")
q_fun = [sp.Function(name)(t) for name in LEG_NAMES]
q_sym = sp.symbols("q0 q1 q2")
dq_sym = sp.symbols("dq0 dq1 dq2")
ddq_sym = sp.symbols("ddq0 ddq1 ddq2")

# Constants of one leg and of the mechanism.
beta, l3, m2, m3, c2, c3, g = sp.symbols("beta l3 m2 m3 c2 c3 g")
J2 = sp.symbols("J2x J2y J2z")  # principal moments about A2, frame 2 (eq. 22)
J3 = sp.symbols("J3x J3y J3z")  # principal moments about A3, frame 3
k = sp.symbols("k0 k1 k2")  # direction of +z0 (gravity) in the base-joint frame at phi10 = 0
LEG_CONSTANTS = (beta, l3, m2, m3, c2, c3, *J2, *J3, g, *k)
mp = sp.Symbol("mp")


def rot_x(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0], [0, c, s], [0, -s, c]])


def rot_y(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def rot_z(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, s, 0], [-s, c, 0], [0, 0, 1]])


u1 = sp.Matrix([1, 0, 0])
u3 = sp.Matrix([0, 0, 1])


def cross(a, b):
    return a.cross(b)


def leg_chain(phi10, phi21):
    """The rotation chain of one leg (eqs. 2-3), written once: ``rot(z, phi10)`` (the part
    of p10 that moves; its constant part is the base-joint frame), ``p21`` and ``p32``."""
    p21 = rot_z(phi21) * rot_z(beta) * rot_x(sp.pi / 2).T  # eq. (2)-(3)
    return rot_z(phi10), p21, rot_y(sp.pi / 2)


def leg_lagrangian():
    """L_2 + L_3 of eq. (22) for one leg, with the velocities of eq. (23)."""
    phi10, phi21, lam = q_fun
    dphi10, dphi21, dlam = (sp.diff(q, t) for q in q_fun)
    p10_phi, p21, p32 = leg_chain(phi10, phi21)  # p10 = rot(z, phi10) [a_delta theta3 a_alpha]
    omega20 = dphi10 * p21 * u3 + dphi21 * u3  # eq. (23)
    omega30 = p32 * omega20
    r32 = lam * u1
    v30 = p32 * cross(omega20, r32) + dlam * u3  # eq. (23)
    r_c2 = c2 * u1
    r_c3 = c3 * u3
    down2 = p21 * p10_phi * sp.Matrix(k)  # +z0 in frame 2
    down3 = p32 * down2
    j2 = sp.diag(*J2)
    j3 = sp.diag(*J3)
    # z0 points down: the potential of each body is -m g z, so L carries +m g z
    # (docs/theory.md#energy-balance).
    lagrangian2 = (omega20.T * j2 * omega20)[0] / 2 + m2 * g * r_c2.dot(down2)
    lagrangian3 = (
        m3 * v30.dot(v30) / 2
        + (omega30.T * j3 * omega30)[0] / 2
        + m3 * v30.dot(cross(omega30, r_c3))
        + m3 * g * (r32.dot(down2) + r_c3.dot(down3))
    )
    energy = (
        (omega20.T * j2 * omega20)[0] / 2
        - m2 * g * r_c2.dot(down2)
        + m3 * v30.dot(v30) / 2
        + (omega30.T * j3 * omega30)[0] / 2
        + m3 * v30.dot(cross(omega30, r_c3))
        - m3 * g * (r32.dot(down2) + r_c3.dot(down3))
    )
    return lagrangian2 + lagrangian3, energy


def momentum_rates():
    """d/dt of the linear momentum and of the angular momentum about A1 (fixed) of the
    cylinder and the piston, components in the base-joint frame at phi10 = 0 (constant)."""
    phi10, phi21, lam = q_fun
    dphi10, dphi21 = sp.diff(phi10, t), sp.diff(phi21, t)
    p10_phi, p21, p32 = leg_chain(phi10, phi21)
    from2 = p10_phi.T * p21.T  # frame 2 -> base-joint frame
    from3 = from2 * p32.T
    omega20 = dphi10 * p21 * u3 + dphi21 * u3  # eq. (23), frame 2
    omega30 = p32 * omega20
    centre2 = from2 * (c2 * u1)  # A1 -> C2
    centre3 = from2 * (lam * u1) + from3 * (c3 * u3)  # A1 -> C3
    velocity3 = sp.diff(centre3, t)
    j3_centre = sp.diag(*J3) - m3 * c3**2 * sp.diag(1, 1, 0)  # parallel axes: A3 -> C3
    angular2 = from2 * (sp.diag(*J2) * omega20)  # A2 = A1 is fixed: H = J_A omega
    angular3 = from3 * (j3_centre * omega30) + m3 * centre3.cross(velocity3)
    rates = [
        m2 * sp.diff(centre2, t, 2),
        sp.diff(angular2, t),
        m3 * sp.diff(velocity3, t),
        sp.diff(angular3, t),
    ]
    return [to_symbols(sp.expand(component)) for rate in rates for component in rate]


def euler_lagrange(lagrangian, coordinates):
    """``d/dt(dL/dqdot_k) - dL/dq_k`` for each coordinate (eq. 19, left-hand side)."""
    return [
        sp.diff(sp.diff(lagrangian, sp.diff(q, t)), t) - sp.diff(lagrangian, q) for q in coordinates
    ]


def to_symbols(expression):
    """Replace q(t) and its derivatives by plain symbols, highest derivative first."""
    expression = expression.subs(
        {sp.diff(q, t, 2): ddqs for q, ddqs in zip(q_fun, ddq_sym, strict=True)}
    )
    expression = expression.subs({sp.diff(q, t): dqs for q, dqs in zip(q_fun, dq_sym, strict=True)})
    return expression.subs(dict(zip(q_fun, q_sym, strict=True)))


def leg_end():
    """``A4 - A1`` in the base-joint frame at phi10 = 0:
    ``rot(z, phi10)^T p21^T (r32 + p32^T r43)``."""
    phi10, phi21, lam = q_sym
    p10_phi, p21, p32 = leg_chain(phi10, phi21)
    return p10_phi.T * p21.T * (lam * u1 + p32.T * (l3 * u3))


class _Printer(NumPyPrinter):
    def __init__(self):
        super().__init__({"fully_qualified_modules": False, "inline": True})


def function_source(name, arguments, outputs, doc):
    """NumPy source of ``name(arguments) -> tuple(outputs)``, common subexpressions shared."""
    printer = _Printer()
    replacements, reduced = sp.cse(outputs, symbols=sp.numbered_symbols("x"), optimizations=None)
    lines = [f"def {name}({', '.join(str(a) for a in arguments)}):", f'    """{doc}"""']
    for symbol, expression in replacements:
        lines.append(f"    {symbol} = {printer.doprint(expression)}")
    lines.append(f"    zero = 0.0 * ({' + '.join(str(a) for a in arguments[:3])})")
    results = ", ".join(f"zero + {printer.doprint(e)}" for e in reduced)
    lines.append(f"    return ({results},)")
    return "\n".join(lines) + "\n"


def generate() -> str:
    """The text of the generated module."""
    lagrangian, energy = leg_lagrangian()
    leg_lhs = [sp.expand(to_symbols(e)) for e in euler_lagrange(lagrangian, q_fun)]
    leg_energy = to_symbols(energy)

    # Platform (eq. 22 with the gravity sign of docs/theory.md#energy-balance): L_p = mp |v|^2 / 2
    # + mp g z.
    xyz = [sp.Function(n)(t) for n in ("x", "y", "z")]
    lagrangian_p = mp * sum(sp.diff(c, t) ** 2 for c in xyz) / 2 + mp * g * xyz[2]
    platform_lhs = euler_lagrange(lagrangian_p, xyz)
    acc = sp.symbols("ddx ddy ddz")
    platform_lhs = [
        e.subs({sp.diff(c, t, 2): a for c, a in zip(xyz, acc, strict=True)}) for e in platform_lhs
    ]

    end = leg_end()
    jacobian = end.jacobian(sp.Matrix(q_sym))  # d(A4 - A1)/d(phi10, phi21, lambda32)
    rate = jacobian * sp.Matrix(dq_sym)
    quadratic = rate.jacobian(sp.Matrix(q_sym)) * sp.Matrix(dq_sym)  # d/dt(J) qdot

    leg_args = (*q_sym, *dq_sym, *ddq_sym, *LEG_CONSTANTS)
    parts = [
        '"""Lagrange\'s equations of the 3-UPU, generated by tools/generate_lagrange.py.\n\n'
        f"Generated with SymPy {sp.__version__}. Do not edit: run\n"
        "``python tools/generate_lagrange.py`` instead. Argument names: ``q0, q1, q2`` are\n"
        "phi10, phi21, lambda32 of one leg (rad, rad, m), ``dq*`` their rates and ``ddq*``\n"
        "their accelerations; ``k0, k1, k2`` the direction of +z0 in the base-joint frame at\n"
        'phi10 = 0; inertia moments about the joints (eq. 22). Every function broadcasts.\n"""\n'
        "\n"
        "from numpy import cos, sin\n\n"
        "# The constants of one leg, in the order of the functions' arguments after the\n"
        "# joint variables (upu3.model.constants.LegConstants has the same fields).\n"
        f"LEG_CONSTANTS = ({', '.join(repr(str(c)) for c in LEG_CONSTANTS)})\n",
        function_source(
            "leg_equations",
            leg_args,
            leg_lhs,
            "d/dt(dL/dqdot) - dL/dq of one leg's phi10, phi21, lambda32 (eqs. 19, 22, 23).",
        ),
        function_source(
            "leg_energy",
            (*q_sym, *dq_sym, *LEG_CONSTANTS),
            [leg_energy],
            "Kinetic plus potential energy of one leg's cylinder and piston, J.",
        ),
        function_source(
            "leg_momentum_rates",
            (*q_sym, *dq_sym, *ddq_sym, beta, m2, m3, c2, c3, *J2, *J3),
            momentum_rates(),
            "Rates of momentum (N) and of angular momentum about A1 (N m) of the cylinder,\n"
            "    then the piston, base-joint frame: (p2, H2, p3, H3), 12 components.",
        ),
        function_source(
            "platform_equations",
            (*acc, mp, g),
            platform_lhs,
            "d/dt(dL/dqdot) - dL/dq of the platform's x, y, z (eq. 22).",
        ),
        function_source(
            "leg_end_jacobian",
            (*q_sym, beta, l3),
            list(jacobian),
            "d(A4 - A1)/d(phi10, phi21, lambda32), row-major 3 x 3, base-joint frame.",
        ),
        function_source(
            "leg_end_quadratic",
            (*q_sym, *dq_sym, beta, l3),
            list(quadratic),
            "d/dt(jacobian) qdot: the velocity terms of the constraint at acceleration level.",
        ),
    ]
    return "\n\n".join(parts)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare, do not write")
    args = parser.parse_args()
    text = generate()
    if args.check:
        if OUTPUT.read_text() != text:
            print(
                f"{OUTPUT} is out of date: run python tools/generate_lagrange.py",
                file=sys.stderr,
            )
            return 1
        print(f"{OUTPUT} is up to date")
        return 0
    OUTPUT.write_text(text)
    print(f"wrote {OUTPUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
