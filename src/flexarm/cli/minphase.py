"""``flexarm minphase``, ``flexarm passivity`` and ``flexarm rootlocus zeros`` (Fig. 2)."""

from __future__ import annotations

import click

from ..budget import Cost
from ..fileio import FIGURE_SUFFIXES
from ..ranges import BREAKAWAY_COUNT_RANGE, RADII_RANGE, RESIDUE_COUNT_RANGE, ZERO_PAIRS_RANGE
from ._common import KType, arm_options, emit, force_option, number_option, output_path, within_budget, wrote
from .rootlocus import rootlocus_group

#: measured cost: seconds per breakaway, and per (m^2, k value) of the argument-principle counts
MINPHASE_COST = {"per_breakaway": 6e-5, "per_radius2": 1e-4, "bytes_per_breakaway": 2000.0}


def minphase_cost(count: int, radii: int) -> Cost:
    """Estimated cost of ``flexarm minphase``: the breakaways and the zero counts on the regime grid."""
    c = MINPHASE_COST
    counts = c["per_radius2"] * len(REGIME_K) * sum(m * m for m in range(1, radii + 1))
    return Cost(0.5 + c["per_breakaway"] * count + counts, c["bytes_per_breakaway"] * count,
                f"{count} breakaways and zero counts up to radius m = {radii}")

#: the regime grid of k (each regime of G_yu, its boundaries +- 1e-6) for the argument-principle counts
REGIME_K = (-1000.0, -1.0, 0.0, 0.3, 0.5, "K-1e-6", "K+1e-6", 0.7, 0.95)


def register(group: click.Group) -> None:
    group.add_command(minphase_cmd)
    group.add_command(passivity_cmd)
    rootlocus_group.add_command(zeros_cmd)


def _regime_counts(m: int) -> list[dict]:
    from ..analysis.minphase import K_LIMIT, count_rhp_zeros

    out = []
    for k in REGIME_K:
        kk = K_LIMIT - 1e-6 if k == "K-1e-6" else K_LIMIT + 1e-6 if k == "K+1e-6" else k
        out.append({"k": kk, "label": str(k), "by_radius": [count_rhp_zeros(kk, i).to_dict() for i in range(1, m + 1)]})
    return out


@click.command("minphase", short_help="Breakaways and the exact minimum-phase set of k (Sec. 2.2).")
@number_option("--count", rng=BREAKAWAY_COUNT_RANGE, default=10,
               help="Number of breakaways (double zeros with k < 1) to compute.")
@click.option("--certified", is_flag=True, help="Add rigorous ball-arithmetic enclosures (python-flint arb).")
@number_option("--radii", rng=RADII_RANGE, default=6,
               help="Argument-principle RHP zero counts in |beta| < c_2m for m = 1..RADII on the regime grid "
                    "(0: skip).")
@force_option
@arm_options
def minphase_cmd(count, certified, radii, force, arm, as_json):
    """Breakaways, the exact minimum-phase set of k and the paper's claims (Sec. 2.2, Fig. 2, Table 1).

    The zeros of G_yu do not depend on the paper's arm (Eq. 22 is dimensionless). For a real arm
    (tip rotary inertia, compliant contact; --params) the certified minimum-phase set and the
    passivity interval of k of that arm instead.
    """
    from ..analysis.minphase import minimum_phase_analysis, table1_revisited
    from .modes import general_minphase

    if not arm.uses_paper_model:
        return general_minphase(arm, as_json)

    within_budget(minphase_cost(count, radii), force=force, hint="lower --count or --radii")
    r = minimum_phase_analysis(count, certified=certified)
    d = r.to_dict()
    d["table1_revisited"] = table1_revisited()
    if radii:
        d["zero_counts"] = _regime_counts(radii)
    if as_json:
        emit(d)
        return
    click.echo(str(r))
    if radii:
        click.echo(f"\nRHP zeros of G_yu in |s_hat| < c_2m^2, m = 1..{radii} (argument principle; each count "
                   "checked as total - axis):")
        click.echo(f"  {'k':<26} " + " ".join(f"{'m=' + str(m):>4}" for m in range(1, radii + 1)) + "   verdict")
        for row in d["zero_counts"]:
            cells = " ".join(f"{c['rhp_sector']:>4}" for c in row["by_radius"])
            ok = all(c["agree"] for c in row["by_radius"])
            click.echo(f"  {row['k']:<26.16g} {cells}   {'agrees with the axis analysis' if ok else 'MISMATCH'}")
    bad = [e for e in d["table1_revisited"] if e["exact_verdict"] != "agrees"]
    click.echo("\nTable 1 entries the exact equation does not reproduce (with the 6-pair truncation):")
    for e in bad:
        ex = "no real root" if e["exact_beta"] is None else f"{e['exact_beta']:.5f}"
        tr = "none" if e["truncated_beta"] is None else f"{e['truncated_beta']:.5f}"
        click.echo(f"  k = {e['k']}, n = {e['n']}: printed {e['paper_beta']:.3f}, exact {ex}, 6-pair {tr}")


@click.command("passivity", short_help="Is G_yu/s_hat passive? Residues and interlacing (Sec. 2.3).")
@click.option("--k", "k", type=KType(), required=True, help="Output weight. Range: [-1e6, 1).")
@number_option("--count", rng=RESIDUE_COUNT_RANGE, default=10, help="Residues / interlacing checked for i = 1..COUNT.")
@arm_options
def passivity_cmd(k, count, arm, as_json):
    """Is G_yu/s_hat passive (positive real) at this k? Residues, interlacing, PR test (Sec. 2.3)."""
    from ..analysis.passivity import passivity
    from .modes import general_passivity

    if not arm.uses_paper_model:
        return general_passivity(arm, k, count, as_json)

    r = passivity(k, count, arm)
    if as_json:
        emit(r.to_dict())
    else:
        click.echo(str(r))


@click.command("zeros", short_help="Fig. 2: the root locus of the zeros of G_yu in k.")
@number_option("--pairs", rng=ZERO_PAIRS_RANGE, default=6, help="Pole-zero pairs of the truncated Eq. (21).")
@click.option("--exact", is_flag=True, help="Overlay the exact transcendental locus (Eq. 22).")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="Write the figure (.png, .svg or .pdf).")
@arm_options
def zeros_cmd(pairs, exact, out, arm, as_json):
    """Fig. 2: root locus of the zeros of G_yu for k in (-inf, 1), truncated and (with --exact) exact."""
    from ..analysis.minphase import fig2_figure, zeros_root_locus
    from ..fileio import save_figure
    from .modes import refuse_general

    refuse_general(arm, "Fig. 2 (the root locus of the zeros in k)", "flexarm minphase --params (the set of k)")

    output_path(out, "--out", suffixes=FIGURE_SUFFIXES)
    loc = zeros_root_locus(pairs, exact)
    if out is not None:
        save_figure(fig2_figure(loc), out)
    d = loc.to_dict()
    if out is not None:
        d["figure"] = out
    if as_json:
        emit(d)
    else:
        for b in d["six_pair_breakaways"]:
            if b["in_range"]:
                click.echo(f"{pairs}-pair breakaway: s_hat = +-{b['shat']:.6f}j at k = {b['k']:.6f}")
        for b in d["exact_breakaways"]:
            click.echo(f"exact breakaway:  s_hat = +-{b['shat']:.6f}j at k = {b['k']:.7f}")
    wrote(out, as_json=as_json)
