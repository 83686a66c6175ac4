"""File formats, read and written: YAML input and its validation with line numbers (`yamlfile`), the
engine's dumps and its one thermo parser (`dumps`), run.h5, the one file a run's results live in
(`runfile`), and the one way the package writes a file, atomically (`atomic`).

It owns the bytes on disk and nothing of their physics. It may import only the foundation modules
(`dustcampaign.errors`, `paths`, `limits`).
"""
