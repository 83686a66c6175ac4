"""dustcampaign: collision campaigns of dust aggregates on LIGGGHTS, after Umstätter & Urbassek (2021).

The subpackages follow the data flow and import only downward, in this order (tests/test_layers.py
checks it): the foundation modules here (`errors`, `paths`, `limits`, and `channels`, the one table
of the energy channels' names), then `io` (file formats),
`engine` (building and launching liggghts-dust, rendering decks), `model` (materials, contact
parameters, two-grain checks), `assembly` (aggregates and the collision scene), `analysis` (fragments,
energy, density of one run), `store` (the run store, its records and cached summaries), `workflow`
(sweeps, campaigns, runs, executors), `report` (the campaign table, the scaling fit, figures), and at
the top `cli` and `testing`.
"""
