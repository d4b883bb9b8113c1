#!/usr/bin/env python3
"""Run the same two-sphere impacts with pair pdem/hertz/mindlin and stock pair granular
(hertz/material + mindlin, damping coeff_restitution) and print both, with the Hertz theory.

Two steel spheres (R = 10 mm, E = 206 GPa, nu = 0.28, rho = 7833) meet at 1 m/s head-on
(elastic, and with restitution 0.5), and with a tangential relative velocity of 1 m/s too
(45 degrees) with friction 0.3. usage: tools/compare_granular.py
"""
import math
import sys

from pdem import runner
R, E, NU, RHO = 0.01, 206e9, 0.28, 7833.0
OURS = {
    "elastic": f"pair_style pdem/hertz/mindlin\npair_coeff * * E {E} nu {NU}",
    "e=0.5": f"pair_style pdem/hertz/mindlin\npair_coeff * * E {E} nu {NU} restitution 0.5",
    "oblique, friction 0.3": f"pair_style pdem/hertz/mindlin\npair_coeff * * E {E} nu {NU} restitution 0.5 friction 0.3",
}
STOCK = {
    "elastic": f"pair_style granular\npair_coeff * * hertz/material {E} 0.0 {NU} tangential linear_nohistory 0.0 0.0",
    "e=0.5": f"pair_style granular\npair_coeff * * hertz/material {E} 0.5 {NU} tangential linear_nohistory 0.0 0.0 "
             "damping coeff_restitution",
    "oblique, friction 0.3": f"pair_style granular\npair_coeff * * hertz/material {E} 0.5 {NU} tangential mindlin "
                             "NULL 1.0 0.3 damping coeff_restitution",
}


def deck(pair, oblique):
    vt = 0.5 if oblique else 0.0
    return f"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 1 box
create_atoms 1 single {-R - 1e-6} 0 0 units box
create_atoms 1 single {R + 1e-6} 0 0 units box
set group all diameter {2 * R}
set group all density {RHO}
velocity all set 0 0 0 units box
set atom 1 vx 0.5 vy {vt}
set atom 2 vx -0.5 vy {-vt}
{pair}
fix nve all nve/sphere
variable D equal {2 * R}-(x[2]-x[1])
variable F equal -fx[1]
variable Ft equal fy[1]
variable v equal vx[1]-vx[2]
variable vy equal vy[1]-vy[2]
thermo_style custom step time v_D v_F v_Ft v_v v_vy
thermo_modify format float %.12g
thermo 1
timestep 3e-8
run 3000
"""


def run(pair, oblique):
    try:
        rows = runner.run(text=deck(pair, oblique)).log.tables()[0].rows
    except runner.RunError as err:
        sys.exit(f"compare_granular: {err}")
    touching = [r for r in rows if r[2] > 0]
    return {"overlap": max(r[2] for r in rows), "force": max(r[3] for r in rows),
            "ft": max(abs(r[4]) for r in rows), "time": touching[-1][1] - touching[0][1] + 3e-8,
            "e": -rows[-1][5] / rows[0][5], "vt": rows[-1][6]}


def main():
    m_star = 0.5 * RHO * 4 / 3 * math.pi * R**3
    e_star, r_star, v = E / (2 * (1 - NU**2)), R / 2, 1.0
    d = (15 * m_star * v**2 / (16 * e_star * math.sqrt(r_star))) ** 0.4
    print("Hertz theory (elastic): max overlap %.5e m, max force %.5e N, contact time %.5e s"
          % (d, 4 / 3 * e_star * math.sqrt(r_star) * d**1.5, 2.9433 * d / v))
    print(f"{'case':<24}{'style':<22}{'overlap m':>12}{'force N':>12}{'|Ft| max N':>12}{'t_c s':>12}"
          f"{'e':>8}{'v_t out':>9}")
    for case in OURS:
        for name, table in (("pdem/hertz/mindlin", OURS), ("granular (stock)", STOCK)):
            r = run(table[case], "oblique" in case)
            print(f"{case:<24}{name:<22}{r['overlap']:12.5e}{r['force']:12.5e}{r['ft']:12.4e}{r['time']:12.5e}"
                  f"{r['e']:8.4f}{r['vt']:9.4f}")


if __name__ == "__main__":
    main()
