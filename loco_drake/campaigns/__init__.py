"""Robustness campaigns on Dask distributed: many runs of an experiment, one per case.

``loco-drake campaign push`` pushes the robot of an experiment (``stand``, ``walk``) at
every combination of direction, magnitude (a grid or a per-direction bisection), onset
phase and push duration; the cases run on a Dask cluster (a ``LocalCluster`` or an
existing scheduler), every finished case is appended to ``results.csv`` at once, a rerun
into the same directory skips the finished ones, and the end writes ``summary.json`` and
the push-recovery plots.

Modules: :mod:`~.spec` (the typed spec), :mod:`~.cases` (cases, ids, onsets, the case
function run on the workers), :mod:`~.chains` (grid and bisection chains of cases),
:mod:`~.execute` (the Dask client and the loop), :mod:`~.results` (rows and the CSV),
:mod:`~.summary` (boundaries and ``summary.json``), :mod:`~.plots`, :mod:`~.progress`,
:mod:`~.campaign` (the whole campaign) and :mod:`~.command` (the command line).
"""
