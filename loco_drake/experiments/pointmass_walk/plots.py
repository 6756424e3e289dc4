"""The point-mass walking experiment's plots (Fig. 5.11 and Figs. 5.9/5.10 styles)."""

from __future__ import annotations

from pathlib import Path

#: [s] width of the shading of a velocity push.
PUSH_SHADE_S = 0.05


def write_plots(out: Path, scenario, built, log) -> list:
    """DCM/eCMP tracking, the 3D walk over the terrain and the observer (PNG)."""
    from loco_drake import plotting

    shaded = [(f.start, f.end) for f in scenario.forces]
    shaded += [(p.time, p.time + PUSH_SHADE_S) for p in scenario.pushes]
    plots = [
        plotting.plot_dcm_ecmp_tracking(
            out / "dcm_ecmp_tracking.png", log.t, log.dcm_reference, log.dcm, log.stance,
            log.ecmp_feasible, shaded_intervals=shaded,
            title=f"point-mass walking: {scenario.name}"),
        plotting.plot_pointmass_3d(
            out / "walk_3d.png", built.terrain, log.com, log.dcm, built.plan.footholds,
            log.executed),
    ]
    if log.perturbation_estimate is not None and scenario.forces:
        plots.append(plotting.plot_signals(
            out / "observer.png", log.t,
            {"applied y": log.external_force[:, 1], "estimate y": log.perturbation_estimate[:, 1],
             "applied z": log.external_force[:, 2], "estimate z": log.perturbation_estimate[:, 2]},
            ylabel="force [N]", shaded_intervals=shaded))
    return plots


def write_replay(path: Path, built, log) -> Path:
    """The replay drawn from the log: CoM, feet, DCM, planned and executed footholds."""
    from loco_drake.systems.pointmass_meshcat import write_pointmass_replay

    return write_pointmass_replay(path, built.terrain, log.t, log.com, log.feet, log.contact,
                                  footholds_planned=built.plan.footholds,
                                  footholds_adjusted=log.executed, dcm=log.dcm)
