"""Research studies and probes behind the numbers the docs quote: ablations (the ADP protocol, Model-HDP), the
cart-pole benchmark of the ADP agents, the ANDES reference runs, the performance measurements (``wind-grid-bench
perf`` runs them), the step-schedule and lane-major probes, the Scenario II, IEEE 39-bus and WECC studies, the POD
tuning and the soak test, and the refactor's state snapshot.

The product, the ``wind-grid-bench`` comparison (its CLI, jobs, runner, report, figures and episodes), is the
package above; of this folder it only calls the perf scripts, from its ``perf`` command."""
