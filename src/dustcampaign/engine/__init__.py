"""The LIGGGHTS engine as a tool: building liggghts-dust and libdustgraph.so from native/ (`native`),
launching a deck and reading its exit (`launch`), rendering the Jinja decks of liggghts_templates/
(`decks`), and the digests of the code that shapes a run (`code_digest`).

It knows no physics: what a deck says comes from above. It may import the foundation modules and `io`.
"""
