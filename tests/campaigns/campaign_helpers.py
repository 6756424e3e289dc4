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
