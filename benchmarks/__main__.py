"""``python -m benchmarks``: run the registered benchmarks (see ``benchmarks/README.md``)."""

from benchmarks.runner import main

raise SystemExit(main())
