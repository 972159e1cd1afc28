"""Research studies and probes: ablations, measurements and one-off investigations behind the numbers the docs
quote. The ``wind-grid-bench`` product (the comparison CLI, its jobs, runner, report and figures) is the package
above; nothing there imports from here."""
