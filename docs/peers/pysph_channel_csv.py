"""PySPH Poiseuille dumps -> CSV of the paper's channel (Liu & Chang 2010).

Reads the .npz/.hdf5 dumps of PySPH's poiseuille example (or of
pysph_paper_channel.py beside this file) with pysph's own loaders and writes one
row per dump, in time order:

    t         time in the paper's units: t_example * nu / Ly^2, so that one
              viscous time l^2/nu is 1 s (the paper: l = 1e-3 m, nu = 1e-6 m^2/s)
    vmax      largest fluid v_x in m/s in the paper's units:
              (max u / U_ref) * 2.5e-5, U_ref the example's steady centreline
              speed Vmax = nu Re / Ly
    linf_rel  max over fluid particles of |u - u_exact(y, t)| / U_ref
    rms_rel   RMS over fluid particles of the same

u_exact is the transient of Morris et al. 1997 in the example's own units
(gap Ly from y = 0 to y = Ly, body force fx = 8 nu U_ref / Ly^2):

    u(y,t) = fx/(2 nu) y (Ly - y)
             - sum_n 4 fx Ly^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1)/Ly)
                     exp(-(2n+1)^2 pi^2 nu t / Ly^2)

Usage: python pysph_channel_csv.py OUTPUT_DIR CSV [--re RE] [--nu NU] [--ly LY]
The Reynolds number is read from the run's .info file (its --re argument, else
the example's default 0.0125) unless given; nu = 0.01 and Ly = 1 are the
example's.
"""
import argparse
import glob
import json
import os

import numpy as np
from pysph.solver.utils import get_files, iter_output

V0_PAPER = 2.5e-5  # m/s, F l^2 / (8 nu) for the paper's channel
N_TERMS = 400


def exact_u(y, t, fx, nu, ly):
    u = 0.5 * fx / nu * y * (ly - y)
    for n in range(N_TERMS):
        k = 2 * n + 1
        decay = np.exp(-k * k * np.pi ** 2 * nu * t / ly ** 2)
        if decay < 1e-300:
            break
        u -= (4.0 * fx * ly ** 2 / (nu * np.pi ** 3 * k ** 3)
              * np.sin(np.pi * y * k / ly) * decay)
    return u


def re_from_info(out_dir):
    for info in glob.glob(os.path.join(out_dir, '*.info')):
        with open(info) as f:
            args = json.load(f).get('args', [])
        if '--re' in args:
            return float(args[args.index('--re') + 1])
        for a in args:
            if a.startswith('--re='):
                return float(a.split('=', 1)[1])
    return 0.0125  # the example's default


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('out_dir')
    p.add_argument('csv')
    p.add_argument('--re', type=float, default=None)
    p.add_argument('--nu', type=float, default=0.01)
    p.add_argument('--ly', type=float, default=1.0)
    a = p.parse_args()

    re = a.re if a.re is not None else re_from_info(a.out_dir)
    nu, ly = a.nu, a.ly
    u_ref = nu * re / ly              # the example's Vmax (= nu*re/(2d), d = Ly/2)
    fx = 8.0 * nu * u_ref / ly ** 2   # the example's fx = Vmax*2*nu/d^2

    files = get_files(a.out_dir, 'poiseuille')
    rows = []
    for data, fname in zip(iter_output(files, 'fluid'), files):
        solver_data, fluid = data
        t = float(solver_data['t'])
        real = fluid.tag == 0
        u, y = fluid.u[real], fluid.y[real]
        err = np.abs(u - exact_u(y, t, fx, nu, ly)) / u_ref
        rows.append((t * nu / ly ** 2, u.max() / u_ref * V0_PAPER,
                     err.max(), np.sqrt(np.mean(err ** 2))))
    rows.sort()
    with open(a.csv, 'w') as f:
        f.write('t,vmax,linf_rel,rms_rel\n')
        for r in rows:
            f.write('%.6g,%.6e,%.6e,%.6e\n' % r)
    print('%d rows (%d fluid particles, Re = %g, U_ref = %g) -> %s'
          % (len(rows), real.sum(), re, u_ref, a.csv))


if __name__ == '__main__':
    main()
