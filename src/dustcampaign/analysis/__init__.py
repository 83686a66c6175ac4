"""What one run did, from its run.h5 or plain arrays: fragments (`fragments`), energies and the
energy channels (`energy`), density maps (`density`), the early stop's rule (`settle`), which fragments
have left for good (`departure`), and the per-run summary (`summary`).

Compute only: no engine, no store, no writing. It may import the foundation modules, `io`, `model`
and `engine` (the contact graph, engine/contact_graph.py).
"""
