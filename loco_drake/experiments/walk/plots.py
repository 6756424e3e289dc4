"""The walking experiment's plots: DCM/eCMP tracking (Fig. 5.13), contact forces and the
disturbance observer (Fig. 5.16)."""

from __future__ import annotations

from pathlib import Path

#: [m/s²] gravity of the eCMP of the contact forces (5.33).
GRAVITY = 9.81


def write_plots(out: Path, scenario, built, log) -> list:
    """Fig. 5.13 style DCM/eCMP tracking, Fig. 5.16 observer plot, contact forces (PNG)."""
    from loco_drake import plotting

    shade = []
    push = scenario.push
    if push.force > 0:
        shade.append((push.start, push.end, "push"))
    if scenario.lean.force > 0:
        shade.append((scenario.lean.start, float(log.t[-1]), "lean force"))
    # eCMP of the QP's contact forces (5.33): x − (b²/m) F_contact
    contact_force = log.foot_wrenches[:, 3:6] + log.foot_wrenches[:, 9:12]
    ecmp = log.com - (built.dz_vrp / GRAVITY) * contact_force / _mass(built)
    paths = [plotting.plot_dcm_ecmp_tracking(
        out / "dcm_ecmp_tracking.png", log.t, log.dcm_reference, log.dcm, log.ecmp_reference,
        ecmp, shaded_intervals=shade, title=f"whole-body walking: {scenario.name}")]
    paths.append(plotting.plot_signals(
        out / "contact_forces.png", log.t,
        {"left foot F": log.foot_wrenches[:, 3:6], "right foot F": log.foot_wrenches[:, 9:12]},
        "force [N]", shade, title="QP contact forces per foot (world)"))
    paths.append(plotting.plot_task_residuals(
        out / "qp_task_residuals.png", log.t, log.qp_task_residuals, log.contact_state, shade,
        title=f"how far the QP missed each task ({scenario.name})"))
    if log.perturbation_estimate is not None and scenario.lean.force > 0:
        paths.append(plotting.plot_signals(
            out / "observer.png", log.t,
            {"applied y": log.perturbation[:, 1],
             "estimate y": log.perturbation_estimate[:, 1]},
            "force [N]", shade, title="disturbance observer (Fig. 5.16)"))
    return paths


def _mass(built) -> float:
    plant = built.plant
    return plant.CalcTotalMass(plant.CreateDefaultContext(), [built.robot_instance])
