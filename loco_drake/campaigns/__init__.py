"""Robustness campaigns on Dask distributed: many runs of an experiment, one per case.

``loco-drake campaign push`` pushes the robot of an experiment (``stand``, ``walk``) at
every combination of direction, magnitude (a grid or a per-direction bisection), onset
phase and push duration; the cases run on a Dask cluster (a ``LocalCluster`` or an
existing scheduler), every finished case is appended to ``results.csv`` at once, a rerun
into the same directory skips the finished ones, and the end writes ``summary.json`` and
the push-recovery plots.

``loco-drake campaign random`` runs an experiment many times, each with its own draw of
model and world errors (a Monte-Carlo campaign), and ``loco-drake campaign tune`` an
Optuna study over config fields, its trials on the same executor.

Modules: :mod:`~.spec` (the push spec and the checks every spec shares), :mod:`~.cases`
(cases, ids, onsets, the case function run on the workers), :mod:`~.chains` (grid and
bisection chains of cases), :mod:`~.random_spec` and :mod:`~.monte_carlo` (the Monte-Carlo
spec, draws, cases, rows and summary), :mod:`~.tune` (the study), :mod:`~.execute` (the
Dask client and the loop), :mod:`~.results` (rows and the CSV), :mod:`~.summary`
(boundaries and ``summary.json``), :mod:`~.plots`, :mod:`~.monte_carlo_plots`,
:mod:`~.progress`, :mod:`~.campaign` (whole campaigns) and :mod:`~.command` (the command
line).
"""
