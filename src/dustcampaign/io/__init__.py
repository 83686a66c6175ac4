"""File formats, read and written: YAML input (`yamlfile`), the engine's dumps and thermo output
(`dumps`), and run.h5, the one file a run's results live in (`runfile`).

It owns the bytes on disk and nothing of their physics. It may import only the foundation modules
(`dustcampaign.errors`, `paths`, `limits`).
"""
