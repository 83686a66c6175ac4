"""The LIGGGHTS engine and its native library as tools: building liggghts-dust and libdustgraph.so from
native/ (`native`), launching a deck and reading its exit (`launch`), rendering the Jinja decks of
liggghts_templates/ from the model's contact parameters and the names of channels.py (`decks`), the
contact graph of a frame through libdustgraph.so (`contact_graph`), the two- and three-grain scenes that
check the engine against the model (`contact_check`), and the digests of the code that shapes a run
(`code_digest`).

It may import the foundation modules, `io` and `model`; it knows nothing of aggregates or runs.
"""
