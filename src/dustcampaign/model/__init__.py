"""The physics of grains and contacts: materials and their derived quantities (`materials`), the
contact parameters a deck takes (`contact_model`), two-body collision quantities (`pair`), and the
timestep and scene bounds (`timestep_limits`, `scene_limits`).

It may import the foundation modules and `io`; it renders no deck, runs no engine and knows nothing of
aggregates or runs (the engine layer above checks the engine against it: engine/contact_check.py).
"""
