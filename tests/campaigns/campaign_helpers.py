"""Helpers of the campaign tests: case functions that do not simulate."""


def rule_function(limits: dict, raise_at=None):
    """A case function that does not simulate: a case survives when its force is at most
    ``limits[angle]`` [N]; the case at angle ``raise_at`` raises. Nested, so Dask pickles
    it by value for worker processes."""

    def run(case):
        from loco_drake.campaigns.results import case_row

        if raise_at is not None and case.angle_deg == raise_at:
            raise RuntimeError(f"no case at {case.angle_deg} deg")
        ok = case.force_n <= limits[case.angle_deg]
        return case_row(case, {"completed": True, "fell": not ok, "qp": {"failures": 0}},
                        None, 0.0)

    return run


def mass_rule_function(limit: float, raise_sample=None):
    """A Monte-Carlo case function that does not simulate: a case survives when its drawn
    ``errors.mass_scale`` is at most ``limit``, its DCM error RMS is ``mass_scale - 1``
    [m]; sample ``raise_sample`` raises."""

    def run(case):
        from loco_drake.campaigns.monte_carlo import random_row

        if raise_sample is not None and case.sample == raise_sample:
            raise RuntimeError(f"no sample {case.sample}")
        scale = dict(case.values)["errors.mass_scale"]
        ok = scale <= limit
        metrics = {"completed": True, "fell": not ok, "steps_completed": 4 if ok else 2,
                   "steps_planned": 4, "dcm_error_rms_m": abs(scale - 1.0),
                   "dcm_error_max_m": 2 * abs(scale - 1.0), "foothold_error_max_m": 0.01}
        return random_row(case, metrics, None, 0.0)

    return run


def gain_rule_function(best: float):
    """A Monte-Carlo case function that does not simulate, for tuning: the DCM error RMS
    of a case is ``(k_xi - best)² / 10 + |mass_scale - 1| / 100`` [m] with ``k_xi`` the
    case's ``dcm.k_xi`` setting; every case survives."""

    def run(case):
        from loco_drake.campaigns.monte_carlo import random_row

        k_xi = case.context.settings_dict()["dcm.k_xi"]
        scale = dict(case.values)["errors.mass_scale"]
        error = (k_xi - best) ** 2 / 10.0 + abs(scale - 1.0) / 100.0
        metrics = {"completed": True, "fell": False, "steps_completed": 4,
                   "steps_planned": 4, "dcm_error_rms_m": error}
        return random_row(case, metrics, None, 0.0)

    return run
