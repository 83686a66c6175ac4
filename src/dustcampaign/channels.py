"""The energy channels (paper Eqs. 20-21) and the engine's energy columns: one row each, every name in it.

A work channel has one key (the paper's name, "f_n", which the analysis, Table 1 and the figures use),
the engine's name of it (the fix dust_energy column and thermo variable, "w_fn": native/README.md), its
1-based column k of f_dust_energy[k], and its campaign-table column. Every other module takes these
names from here, the decks of liggghts_templates/ included (engine/decks.py hands them to the
templates); none builds one from another. Names only.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EnergyColumn:
    """One column of the engine's per-atom fix dust_energy (f_dust_energy[index]), also a thermo variable."""

    engine: str  # the engine's name: the thermo variable v_<engine>, printed as <engine>
    index: int  # 1-based column of fix dust_energy

    @property
    def per_atom(self) -> str:
        """The per-atom dump column."""
        return f"f_dust_energy[{self.index}]"


@dataclass(frozen=True)
class Channel(EnergyColumn):
    """A work channel: the cumulative work done by one force or torque (negative: dissipated)."""

    key: str = ""  # the paper's name, as analysis and Table 1 key it
    label: str = ""  # in words, for figures
    subscript: str = ""  # W_<subscript>, P_<subscript> in figures

    @property
    def table_column(self) -> str:
        """The campaign table's column of the channel's work at Table 1's time [J]."""
        return f"W_{self.key}_J"


# Table 1 order
WORK_CHANNELS: tuple[Channel, ...] = (
    Channel("w_fn", 1, key="f_n", label="normal force", subscript="fn"),
    Channel("w_fs", 2, key="f_s", label="sliding force", subscript="fs"),
    Channel("w_tr", 3, key="t_r", label="rolling torque", subscript="tr"),
    Channel("w_ts", 4, key="t_s", label="sliding torque", subscript="ts"),
    Channel("w_tt", 5, key="t_t", label="twisting torque", subscript="tt"),
)
POTENTIAL = EnergyColumn("e_pot", 6)  # stored elastic + adhesive energy [J]
SPRING = EnergyColumn("e_spring", 7)  # energy stored in the friction springs [J]
ENERGY_COLUMNS: tuple[EnergyColumn, ...] = (*WORK_CHANNELS, POTENTIAL, SPRING)  # f_dust_energy[1..7]
# the energy columns a collision deck dumps with every frame (the spring energy is in the thermo output only)
FRAME_COLUMNS: tuple[EnergyColumn, ...] = (*WORK_CHANNELS, POTENTIAL)

CHANNELS: tuple[str, ...] = tuple(c.key for c in WORK_CHANNELS)  # the keys: f_n f_s t_r t_s t_t
BY_KEY: dict[str, Channel] = {c.key: c for c in WORK_CHANNELS}

assert [c.index for c in ENERGY_COLUMNS] == list(range(1, len(ENERGY_COLUMNS) + 1))
