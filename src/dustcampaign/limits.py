"""Upper bounds on what a user's input may ask for, each with the reason it is where it is.

Numbers only: the modules that read input (yamlfile, sweep) refuse what exceeds them.
"""

from __future__ import annotations

# A sweep or material file is a few kilobytes (campaigns/paper.yaml: 0.7 kB; a sweep listing 10 000
# seeds: 60 kB). Past this size a file is not a sweep, and refusing it before parsing keeps the
# refusal instant (PyYAML reads about 1 MB/s).
MAX_YAML_BYTES = 1024 * 1024

# Nodes of a YAML document counted with every alias expanded: a real sweep has a few hundred; an
# alias bomb ("billion laughs") has billions, which the line-number mapper and pydantic would walk.
MAX_YAML_NODES = 100_000
