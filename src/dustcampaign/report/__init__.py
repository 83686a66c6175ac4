"""What a campaign found: the campaign table, one row a run (`results`), the scaling fit of the
exponents α and β (`scaling`), the per-run plots (`plots`), the campaign's figures (`figures`), and
results/REPORT.md (`paper_report`), put together from one unit per claim of the paper (`design`,
`exponents`, `collapse`, `fig9`, `fig10`, `table1`, `fig11`, `passage`, `figs2_5`, `section31`, `inputs`)
against the paper's numbers, all in `paper_values`.

It reads the store and run records and never runs the engine. It may import every layer below it
(of `workflow` only the sweep reader, for the paper's design in campaigns/paper.yaml), never `cli`.
"""
