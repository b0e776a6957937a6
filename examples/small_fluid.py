"""A small Euler fluid on the sphere: two point vortices, a few frames, energy conservation.
=========================================================================================

The reduced fluid model of Section 5.3 (covder.fluids) on an icosphere, from two
same-sign point vortices, integrated twice: with RK45 (the paper's ode45, energy
conserved to its tolerance) and with the exponential integrator's skew variant (every
step orthogonal: energy conserved to round-off). Prints each method's kinetic energy
ratio E(t) / E(0) and writes, per method, the frames' diagnostics (CSV) and the vorticity
of every frame as cell data of one .vtu (ParaView). Needs no plotting package.

Usage::

    python examples/small_fluid.py [--out DIR] [--level L] [--size N] [--t-end T]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import covder
from covder import fluids

METHODS = ("RK45", "exponential-skew")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("--out", help="output directory (default: a new temporary one)")
    parser.add_argument("--level", type=int, default=3, help="icosphere level (20·4^L faces)")
    parser.add_argument("--size", type=int, default=40, help="fields in the basis, N_D")
    parser.add_argument("--t-end", type=float, default=2.0, help="simulated time")
    parser.add_argument("--frames", type=int, default=5)
    args = parser.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="covder-fluid-"))
    out.mkdir(parents=True, exist_ok=True)

    mesh = covder.shapes.icosphere(args.level)
    basis = covder.VectorBasis(mesh, args.size, n_scalar=min(60, mesh.n_faces))
    model = fluids.FluidModel.build(basis)
    # two vortices of circulation 1, 0.6 apart about the north pole, along x
    faces = fluids.place_vortices(mesh, (0, 0, 1), (1, 0, 0), [(-0.3, 0.0), (0.3, 0.0)])
    a0 = fluids.point_vortex_state(model, faces, [1.0, 1.0], smoothing=0.01)

    print(f"mesh: {mesh.n_faces} faces, N_D = {args.size}, divergence-free subspace "
          f"{model.subspace.shape[1]}, t_end = {args.t_end}, {args.frames} frames")
    for method in METHODS:
        # the exponential integrator takes fixed steps: 0.05 time units is plenty here
        step = {"time_step": 0.05} if method.startswith("exponential") else {}
        sim = fluids.simulate(model, a0, args.t_end, n_frames=args.frames, method=method,
                              **step)
        d = sim.diagnostics
        d.to_csv(out / f"fluid_{method}.csv", index=False)
        covder.export.save_fields(
            out / f"fluid_{method}.vtu", mesh,
            cell_data={f"vorticity_{i:02d}": w for i, w in enumerate(sim.vorticity)})
        ratio = d["energy_ratio"].to_numpy()
        drift = float(np.max(np.abs(ratio - 1.0)))
        print(f"{method}: {sim.n_steps} steps, {sim.wall_seconds:.2f} s; energy ratio at "
              f"t_end {ratio[-1]:.12f}, max |E(t)/E(0) - 1| {drift:.3e}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
