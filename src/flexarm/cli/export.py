"""``flexarm export``: the N-mode state-space model of G_yu (or another output) for MATLAB and python-control."""

from __future__ import annotations

import io
import json
from pathlib import Path

import click

from ..budget import Cost
from ..fileio import json_ready, write_atomic
from ..ranges import EXPORT_MODES_RANGE
from ..validation import InputError
from ._common import KType, arm_options, emit, number_option, output_path, within_budget, wrote

#: file formats and their suffixes
FORMATS = {"mat": ".mat", "npz": ".npz", "json": ".json"}


def register(group: click.Group) -> None:
    group.add_command(export_cmd)


def _encode(model, fmt: str) -> bytes:
    """The model as the bytes of a .mat (scipy.io.savemat), .npz or JSON file."""
    meta = model.metadata()
    if fmt == "json":
        return (json.dumps(json_ready(model.to_dict()), indent=1, allow_nan=False) + "\n").encode()
    flat = {k: v for k, v in meta.items() if isinstance(v, (str, int, float)) and v is not None}
    flat["arm_name"] = meta["arm"]["name"]
    for key in ("rho", "length", "EI", "hub_inertia"):
        flat[f"arm_{key}"] = meta["arm"][key]
    if meta.get("k") is not None:
        flat["k"] = meta["k"]
    buf = io.BytesIO()
    if fmt == "mat":
        from scipy.io import savemat

        savemat(buf, {**model.matrices(), "omega": model.omega, **flat}, oned_as="column")
    else:
        import numpy as np

        np.savez(buf, **model.matrices(), omega=model.omega, **{k: np.asarray(v) for k, v in flat.items()})
    return buf.getvalue()


@click.command("export", short_help="The N-mode state-space model of G_yu for MATLAB or Python.")
@number_option("--modes", "modes", rng=EXPORT_MODES_RANGE, required=True, help="Number of modes N (2N states).")
@click.option("--format", "fmt", type=click.Choice(list(FORMATS)), default=None,
              help="File format: MATLAB .mat (scipy.io.savemat), numpy .npz or JSON (default: from --out).")
@click.option("--out", "out", type=click.Path(dir_okay=False), required=True, help="The file to write.")
@click.option("--output", "output", type=click.Choice(["y", "lambda", "shear", "theta", "tau"]), default="y",
              show_default=True, help="The output over u: y of Eq. (18) (needs --k), the contact force lambda, "
                                      "the root shear EI v_xxx(0), the joint angle theta or the torque tau.")
@click.option("--k", type=KType(), default=0.4, show_default=True,
              help="Output weight k of Eq. (18) (output y only). Range: [-1e6, 1).")
@click.option("--kind", type=click.Choice(["modes", "pairs"]), default="modes", show_default=True,
              help="N modal terms with the exact residues (Eq. 26) or, for y, the N-pair product (Eq. 25).")
@click.option("--time", "time", type=click.Choice(["physical", "dimensionless"]), default="physical",
              show_default=True, help="Time base: seconds (poles +-j (n pi)^2/T rad/s) or s_hat = T s.")
@arm_options
def export_cmd(modes, fmt, out, output, k, kind, time, arm, as_json):
    """Write the N-mode state-space model x' = A x + B u, y = C x + D u of an output of the arm.

    The variables are A (2N x 2N), B (2N x 1), C (1 x 2N), D (1 x 1), with the states
    x_i = w_i q_i, v_i = q_i' of each mode (q_i'' = -w_i^2 q_i + u); in physical time (the
    default) the poles are +-j (n pi)^2 / T rad/s. Load it with scipy.io.loadmat or MATLAB's
    load, and build the system with control.ss(A, B, C, D) or ss(A, B, C, D).
    Example: `flexarm export --modes 10 --format mat --out gyu.mat`.
    """
    from ..control.export import modal_statespace

    if fmt is None:
        suffix = Path(out).suffix.lower()
        fmt = next((f for f, s in FORMATS.items() if s == suffix), None)
        if fmt is None:
            raise InputError(f"--out {out!r}: give --format (mat, npz or json) or a file ending in .mat, .npz or "
                             ".json", "--format")
    output_path(out, "--out")
    n = 2 * modes
    # measured: JSON 1.4e-6 s and ~140 bytes per matrix element (4000 states: 22 s, 2.2 GB), .mat/.npz ~50x less
    per_s, per_b = (2e-6, 150.0) if fmt == "json" else (4e-8, 30.0)
    within_budget(Cost(0.5 + per_s * n * n, per_b * n * n, f"a {n}-state model as {fmt}"))
    model = modal_statespace(output, modes, k=k if output == "y" else None, kind=kind, time=time, arm=arm)
    write_atomic(out, _encode(model, fmt))
    summary = {"file": str(out), "format": fmt, **model.metadata()}
    if as_json:
        emit(summary)
    else:
        unit = "rad/s" if time == "physical" else "1/T"
        w = model.omega[0] / (model.T if time == "physical" else 1.0)
        click.echo(f"{model.info['model']}: {output}/u, {n} states, {time} time (first pole pair +-j{w:.6g} {unit})")
    wrote(out, as_json=as_json)
