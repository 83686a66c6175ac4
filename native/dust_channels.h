/* The per-atom energy columns of fix dust_energy: their order, count and names, in one place.

   A deck reads them as f_dust_energy[1] .. f_dust_energy[N_CHANNELS] in this order; the Python side
   (dustcampaign.channels) names the same columns in the same order, and the engine prints this table
   (liggghts-dust --dust-channels) so that a test can hold the two together. */

#ifndef DUST_CHANNELS_H
#define DUST_CHANNELS_H

namespace dust {

// the cumulative work of each resistance (paper Eqs. 20-21; negative = dissipated), then the energy
// stored in the contacts now (not cumulative)
enum Channel { W_FN = 0, W_FS, W_TR, W_TS, W_TT, E_POT, E_SPRING, N_CHANNELS };
const int N_WORK_CHANNELS = E_POT;  // the work columns come first

inline const char *channel_name(int channel)
{
  static const char *const names[N_CHANNELS] = {"w_fn", "w_fs", "w_tr", "w_ts", "w_tt", "e_pot", "e_spring"};
  return names[channel];
}

}  // namespace dust

#endif
