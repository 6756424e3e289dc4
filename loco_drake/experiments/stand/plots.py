"""The standing experiment's plots: CoM/DCM, contact forces, torques against limits."""

from __future__ import annotations

from pathlib import Path


def write_plots(out: Path, scenario, built, log) -> list:
    """CoM/DCM, contact forces per foot and torques against their limits (PNG)."""
    from loco_drake import plotting

    push = scenario.push
    shade = [(push.start, push.end, "push")] if push.force > 0 else []
    paths = []
    for axis, name in enumerate("xyz"):
        paths.append(plotting.plot_signals(
            out / f"com_dcm_{name}.png", log.t,
            {f"CoM {name}": log.com[:, axis], f"DCM {name}": log.dcm[:, axis],
             f"{name}_ref": log.com_reference[:, axis]},
            f"{name} [m]", shade, title=f"CoM and DCM ({name})"))
    paths.append(plotting.plot_signals(
        out / "contact_forces.png", log.t,
        {"left foot F": log.foot_wrenches[:, 3:6], "right foot F": log.foot_wrenches[:, 9:12]},
        "force [N]", shade, title="QP contact forces per foot (world)"))
    kernel = built.controller.kernel
    paths.append(plotting.plot_torque_ratios(
        out / "torques.png", log.t, log.actuation, kernel.model.torque_limits,
        kernel.model.joint_names, shade))
    return paths
