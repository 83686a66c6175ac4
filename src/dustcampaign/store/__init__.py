"""The run store and what is derived from it: run directories, their states, locks and integrity
seals (`store`, `runlock`, `integrity`), the cached summary of a done run (`summaries`), and the
compact run records kept in the repository (`records`).

A campaign's state lives here and is read back from here. It may import the foundation modules,
`io`, `engine`, `model` and `analysis`; it never runs the engine.
"""
