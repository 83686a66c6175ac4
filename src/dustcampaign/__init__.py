"""dustcampaign: collision campaigns of dust aggregates on LIGGGHTS, after Umstätter & Urbassek (2021).

For notebooks and scripts, the package exposes a small interface (`__all__`, documented in
`dustcampaign.api`)::

    import dustcampaign as dc
    campaigns = dc.open_campaigns("results")     # a store or a records folder
    table = campaigns.table("scaling")           # a pandas DataFrame, one row per run
    run = campaigns.run(table.run_id[0])         # its series, thermo and frames
    fits = campaigns.scaling_fit("scaling")      # alpha and beta with their errors
    campaigns.figures("scaling", "figures/")     # every figure of `campaign figures`
    u = dc.universe("store/runs/<run-id>")       # a run as an MDAnalysis Universe (SI units)

These names are loaded on first use, so that `import dustcampaign` (and the `campaign` command) stays
quick. The subpackages follow the data flow and import only downward, in this order
(tests/test_layers.py checks it): the foundation modules (`errors`, `paths`, `limits`, and `channels`,
the one table of the energy channels' names), then `io` (file formats), `model` (materials, contact
parameters, timestep bounds), `engine` (building and launching liggghts-dust, rendering decks, the
contact graph, two-grain checks of the engine against the model), `assembly`
(aggregates and the collision scene), `analysis` (fragments, energy, density of one run), `store` (the
run store, its records and cached summaries), `workflow` (sweeps, campaigns, runs, executors), `report`
(the campaign table, the scaling fit, figures), and at the top `cli`, `api` (this interface) and `testing`.
"""

__all__ = ["open_campaigns", "open_run", "universe", "Campaigns", "Run", "ExponentFit", "DustError"]


def __getattr__(name: str):
    """The names of __all__, from dustcampaign.api, imported when first asked for."""
    if name in __all__:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'dustcampaign' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
