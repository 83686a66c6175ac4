"""What a campaign found: the campaign table, one row a run (`results`), the scaling fit of the
exponents α and β (`scaling`), the per-run plots (`plots`) and the campaign's figures (`figures`).

It reads the store and run records and never runs the engine. It may import every layer below it
(it needs none of `workflow` today), never `cli`.
"""
