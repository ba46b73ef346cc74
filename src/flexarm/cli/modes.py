"""``flexarm modes``: the natural frequencies of an arm; and the real-arm forms of ``minphase``/``passivity``.

``flexarm modes --params arm.toml --count N`` lists the natural frequencies of the unforced arm
(tau = 0, the hub free with its inertia I_h), complete (Wittrick-Williams count,
:mod:`flexarm.model.modes`). The other commands call :func:`general_minphase`,
:func:`general_passivity` and :func:`refuse_general` here for an arm that is not the paper's
(``not arm.uses_paper_model``), so that no command returns the rigid-tip answer for a real arm.
"""

from __future__ import annotations

import click

from ..ranges import MODES_COUNT_RANGE
from ..validation import InputError
from ._common import arm_options, emit, number_option


def register(group: click.Group) -> None:
    group.add_command(modes_cmd)


@click.command("modes", short_help="Natural frequencies of any arm, certified complete.")
@number_option("--count", rng=MODES_COUNT_RANGE, default=10, help="Number of positive natural frequencies n = 1..N.")
@click.option("--problem", type=click.Choice(["hub", "u", "clamped"]), default="hub", show_default=True,
              help="hub: tau = 0, hub free (the natural frequencies); u: u = 0 (the poles of G_yu and the other "
                   "u-input functions); clamped: the root clamped (the zeros of theta/u).")
@arm_options
def modes_cmd(count, problem, arm, as_json):
    """Natural frequencies of the arm, ascending, complete (no closed-form bracket needed).

    Undamped (contact and structural damping left out). JSON:
    {"beta": [...], "omega_rad_s": [...], "rigid_body_modes": m, ...}, omega = beta^2/T.
    """
    from ..model.modes import eigenvalues

    nf = eigenvalues(arm, count, problem)
    if as_json:
        emit(nf.to_dict())
    else:
        click.echo(str(arm))
        click.echo(str(nf))


def refuse_general(arm, what: str, instead: str) -> None:
    """One-line :class:`InputError` for a command that exists for the paper's boundary only."""
    if not arm.uses_paper_model:
        raise InputError(f"{what} is the paper's (rigid contact, no tip rotary inertia, no damping); this arm has "
                         f"{arm.describe_tip()}: use {instead}")


def warn_general(k: float, arm) -> None:
    """The passivity warning of a real arm at k (its exact interval of k, :mod:`flexarm.analysis.realarms`)."""
    if arm.contact_stiffness == 0:
        return
    from ..analysis.realarms import passivity_interval
    from ._common import warn

    pi = passivity_interval(_undamped(arm)[0], 200)
    if not pi.contains(k):
        warn(f"k = {k:g} is outside this arm's passive set {pi.k_min:.6g} <= k <= {pi.k_max:.6g} (undamped): a residue "
             "of G_yu/s is negative, so a mode moves into Re s > 0 for small k_I unless damping holds it")


def _undamped(arm):
    if arm.damping or (arm.contact_damping and not arm.rigid_contact):
        return arm.replace(damping=0.0, contact_damping=0.0), True
    return arm, False


def general_minphase(arm, as_json: bool, output: str = "y") -> None:
    """``flexarm minphase`` for a real arm: the certified minimum-phase set and the passivity interval of k."""
    from ..analysis.realarms import minimum_phase_set, passivity_interval

    a, dropped = _undamped(arm)
    mp = minimum_phase_set(a, output=output)
    pi = passivity_interval(a, output=output)
    d = {"arm": arm.to_dict(), "minimum_phase": mp.to_dict(), "passivity": pi.to_dict(),
         "damping_left_out": dropped}
    if as_json:
        emit(d)
        return
    click.echo(str(arm))
    if dropped:
        click.echo("(the sets are those of the undamped arm: contact and structural damping left out)")
    click.echo(str(mp))
    click.echo(str(pi))
    click.echo("paper's boundary for comparison: minimum phase iff k <= 2 - sqrt 2 = 0.5857864, positive real iff "
               "k <= 1/2")


def general_passivity(arm, k: float, count: int, as_json: bool, output: str = "y") -> None:
    """``flexarm passivity --k`` for a real arm: the residues at k and the exact passivity interval."""
    from ..analysis.realarms import minimum_phase_verdict, passivity_interval

    a, dropped = _undamped(arm)
    pi = passivity_interval(a, max(count, 400), output=output)
    res = pi.residues(k)
    mp = minimum_phase_verdict(a, k, output=output)
    bad = [int(i) + 1 for i in range(res.size) if res[i] < 0]
    d = {"k": k, "passive": pi.contains(k), "minimum_phase": mp["minimum_phase"], "interval": pi.to_dict(),
         "residues_l_A_over_2": [float(x) for x in res[:count]], "negative_residue_modes": bad[:50],
         "minimum_phase_check": mp, "damping_left_out": dropped}
    if as_json:
        emit(d)
        return
    click.echo(str(arm))
    click.echo(f"G_yu/s_hat at k = {k:g}: passive = {d['passive']}, minimum phase = {d['minimum_phase']}")
    click.echo(str(pi))
    click.echo("l A_n/2, n = 1..: " + ", ".join(f"{x:.6g}" for x in res[:count]))
    if bad:
        click.echo(f"negative residues (interlacing broken) at modes {bad[:12]}")
