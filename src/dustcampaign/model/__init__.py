"""The physics of grains and contacts: materials and their derived quantities (`materials`), the
contact parameters a deck takes (`contact_model`), which grains touch (`contact_graph`: contact pairs
and connected components), the timestep bounds (`timestep_limits`), and the two-grain checks of the
contact law against the paper (`contact_check`, which runs the engine).

It may import the foundation modules, `io` and `engine`; it knows nothing of aggregates or runs.
"""
