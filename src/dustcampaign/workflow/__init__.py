"""Turning a sweep into runs: the sweep schema and its expansion (`sweep`), one run end to end
(`runner`), the campaign that plans, executes and reports (`campaign`), the cost estimate (`cost`),
and the schedulers (`executors`, `poolworker`, `slurm`, `deadline`).

It may import every layer below it: the foundation modules, `io`, `engine`, `model`, `assembly`,
`analysis` and `store`; never `report` or `cli`.
"""
