/* pair_style gran model dust: see pair_gran_dust.h and native/README.md. */

#include "pair_gran_dust.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "output.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {

const char *ENERGY_FIX_ID = "dust_energy";
const char *HISTORY_FIX_ID = "dust_history";
const std::string STYLE = "pair_style gran model dust";

/* ---- the sub-models --------------------------------------------------------------------
   In the manner of LAMMPS GRANULAR's sub-models, each part of the contact law declares in one
   entry of SUB_MODELS (below) the deck keywords it reads, with their defaults and checks, and the
   slots of the contact history it keeps. The parser, its error messages and the registration of
   the history all read that table. The equations themselves are in dust_contact.h. */

const double INF = std::numeric_limits<double>::infinity();
const double UNSET = std::numeric_limits<double>::quiet_NaN();  // a required number's default

// the values a number may take: from lo to hi, each end included or not
struct Range {
  double lo, hi;
  bool lo_included, hi_included;
};
const Range POSITIVE = {0.0, INF, false, false};
const Range NON_NEGATIVE = {0.0, INF, true, false};
const Range POISSON = {-1.0, 0.5, false, false};

struct Choice {
  const char *name;
  int value;
};

// one deck keyword: a number (in `range`), an on/off switch or one of `choices`
struct Keyword {
  const char *name;
  const char *meaning;            // what it sets (in the message for a missing keyword)
  double DustSettings::*number;   // the member it sets, by kind (the other two are null)
  bool DustSettings::*flag;
  int DustSettings::*choice;
  Range range;                    // number: its allowed values
  bool required;                  // number: the deck must give it
  std::vector<Choice> choices;    // choice: the names the deck may give
  double default_value;           // number; switch: 1 or 0; choice: the value
};

Keyword required_number(const char *name, double DustSettings::*to, Range range, const char *meaning)
{
  Keyword k = {name, meaning, to, nullptr, nullptr, range, true, {}, UNSET};
  return k;
}

Keyword number(const char *name, double DustSettings::*to, Range range, double default_value, const char *meaning)
{
  Keyword k = {name, meaning, to, nullptr, nullptr, range, false, {}, default_value};
  return k;
}

Keyword on_off(const char *name, bool DustSettings::*to, bool default_value, const char *meaning)
{
  Keyword k = {name, meaning, nullptr, to, nullptr, NON_NEGATIVE, false, {}, default_value ? 1.0 : 0.0};
  return k;
}

Keyword choice(const char *name, int DustSettings::*to, std::vector<Choice> choices, int default_value,
               const char *meaning)
{
  Keyword k = {name, meaning, nullptr, nullptr, to, NON_NEGATIVE, false, choices, double(default_value)};
  return k;
}

// a unit's contact history (dust_submodels.h): its first slot and its values
struct UnitHistory {
  int slots;
  const dust::HistoryValue *values;
  int count;
};
template <class Unit>
UnitHistory history_of()
{
  UnitHistory h = {Unit::SLOTS, NULL, 0};
  h.values = Unit::history_values(h.count);
  return h;
}

struct SubModel {
  const char *name;
  std::vector<Keyword> keywords;
  UnitHistory history;  // the springs, and the channel forces of the last step
};                      // (the work trapezoid, README "Energy channels")

typedef DustSettings S;

const SubModel SUB_MODELS[] = {
    {"material",
     {required_number("youngs_modulus", &S::youngs_modulus, POSITIVE, "Young's modulus Y [Pa]"),
      required_number("poisson_ratio", &S::poisson_ratio, POISSON, "Poisson's ratio"),
      required_number("surface_energy", &S::surface_energy, NON_NEGATIVE, "surface energy gamma [J/m^2]"),
      number("youngs_modulus_factor", &S::youngs_modulus_factor, POSITIVE, 1.0, "factor on Y everywhere")},
     {}},
    {"normal",
     {required_number("damping_a", &S::damping_a, NON_NEGATIVE, "viscoelastic time A of Eq. 6 [s]")},
     history_of<dust::Normal>()},
    {"sliding",
     {on_off("sliding", &S::sliding, true, "sliding resistance, Eqs. 9-10")},
     history_of<dust::Sliding<dust::Off> >()},
    {"rolling",
     {on_off("rolling", &S::rolling, true, "rolling resistance, Eq. 11"),
      required_number("rolling_yield_length", &S::rolling_yield_length, POSITIVE, "xi_yield of Eq. 11 [m]")},
     history_of<dust::Rolling<dust::Off> >()},
    {"twisting",
     {on_off("twisting", &S::twisting, true, "twisting resistance, Eq. 12")},
     history_of<dust::Twisting<dust::Off> >()},
    {"friction (of sliding, rolling and twisting)",
     {choice("friction", &S::friction, {{"static", FRICTION_STATIC}, {"kinetic", FRICTION_KINETIC}}, FRICTION_STATIC,
             "springs capped at the yield values, or the kinetic law"),
      choice("rolling_twisting_friction", &S::rolling_twisting_friction,
             {{"as_sliding", FRICTION_AS_SLIDING}, {"static", FRICTION_STATIC}, {"kinetic", FRICTION_KINETIC},
              {"cdt", FRICTION_CDT}},
             FRICTION_AS_SLIDING, "the law of the rolling and twisting torques (cdt: one torque along w_i - w_j)"),
      number("spring_damping", &S::spring_damping, NON_NEGATIVE, UNSET,  // not given: = damping_a
             "viscoelastic time of the static springs [s]"),
      choice("spring_reset", &S::spring_reset,
             {{"total", RESET_TOTAL}, {"elastic", RESET_ELASTIC}, {"history", RESET_HISTORY}}, RESET_ELASTIC,
             "what a slipping spring keeps"),
      choice("sliding_stiffness", &S::sliding_stiffness, {{"mindlin", STIFFNESS_ELASTIC}, {"critical", STIFFNESS_CRITICAL}},
             STIFFNESS_ELASTIC, "the static sliding spring: Mindlin's k_s, or slip at (2 - nu) a / (16 pi)"),
      number("sliding_stiffness_factor", &S::sliding_stiffness_factor, POSITIVE, 1.0,
             "factor on the static sliding spring's stiffness"),
      choice("twisting_stiffness", &S::twisting_stiffness, {{"lubkin", STIFFNESS_ELASTIC}, {"critical", STIFFNESS_CRITICAL}},
             STIFFNESS_ELASTIC, "the static twisting spring: Lubkin's kappa_t, or slip at 1 / (16 pi) rad"),
      number("twisting_stiffness_factor", &S::twisting_stiffness_factor, POSITIVE, 1.0,
             "factor on the static twisting spring's stiffness"),
      number("tangential_youngs_factor", &S::tangential_youngs_factor, POSITIVE, 1.0,
             "extra factor on Y in the yield values of Eqs. 9 and 12"),
      number("kinetic_reg", &S::kinetic_reg, POSITIVE, 2.0, "regularisation factor of the kinetic mode")},
     {}},
    {"output",
     {on_off("energy", &S::energy, true, "energy channels in fix dust_energy")},
     {}},
    {"diagnostics (benchmarks only)",
     {on_off("forces", &S::forces, true, "off: no contact forces at all (the benchmark floor)"),
      on_off("profile", &S::profile, false, "time each part of the contact loop (printed at the end)")},
     {}},
};
const int NSUB_MODELS = sizeof(SUB_MODELS) / sizeof(SUB_MODELS[0]);

/* ---- the parser and its messages, from SUB_MODELS ---- */

[[noreturn]] void stop(Error *error, const std::string &msg)
{
  error->all(FLERR, (STYLE + ": " + msg).c_str());
  std::abort();  // not reached: error->all ends the run
}

std::string keyword_error(const Keyword &k, const std::string &what)
{
  return "keyword '" + std::string(k.name) + "' " + what;
}

std::string format_number(double x)
{
  char text[32];
  snprintf(text, sizeof(text), "%g", x);
  return text;
}

// "must be > 0", "must be >= 0", "must lie in (-1, 0.5)", ...
std::string range_text(const Range &r)
{
  if (r.hi == INF) return std::string("must be ") + (r.lo_included ? ">= " : "> ") + format_number(r.lo);
  return std::string("must lie in ") + (r.lo_included ? "[" : "(") + format_number(r.lo) + ", " +
         format_number(r.hi) + (r.hi_included ? "]" : ")");
}

bool in_range(const Range &r, double x)
{
  return (r.lo_included ? x >= r.lo : x > r.lo) && (r.hi_included ? x <= r.hi : x < r.hi);
}

// "must be static or kinetic"
std::string choices_text(const Keyword &k)
{
  std::string text = "must be ";
  for (size_t c = 0; c < k.choices.size(); c++)
    text += std::string(c == 0 ? "" : c + 1 == k.choices.size() ? " or " : ", ") + k.choices[c].name;
  return text;
}

// "unknown keyword 'x' (known: material: youngs_modulus ...; normal: damping_a; ...)"
std::string unknown_text(const char *key)
{
  std::string text = std::string("unknown keyword '") + key + "' (known:";
  for (int m = 0; m < NSUB_MODELS; m++) {
    text += std::string(m == 0 ? " " : "; ") + SUB_MODELS[m].name + ":";
    for (const Keyword &k : SUB_MODELS[m].keywords) text += std::string(" ") + k.name;
  }
  return text + ")";
}

const Keyword *find_keyword(const char *key)
{
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const Keyword &k : SUB_MODELS[m].keywords)
      if (strcmp(k.name, key) == 0) return &k;
  return NULL;
}

// a JSON string of text (the table's texts hold no control characters)
std::string json_text(const char *text)
{
  std::string out = "\"";
  for (const char *c = text; *c; c++) {
    if (*c == '"' || *c == '\\') out += '\\';
    out += *c;
  }
  return out + "\"";
}

// a JSON number, or null for an unset default and an infinite bound
std::string json_number(double x)
{
  if (std::isnan(x) || std::isinf(x)) return "null";
  char text[40];
  snprintf(text, sizeof(text), "%.17g", x);
  return text;
}

}  // namespace

/* `liggghts-dust --dust-keywords`: SUB_MODELS as JSON, one object per sub-model with its keywords
   (name, kind, meaning, required, default; a number's range, a choice's names) and its history
   values, so that the Python side can check its decks against the engine's own table. */
void PairGranDust::print_keywords(FILE *out)
{
  fprintf(out, "[");
  for (int m = 0; m < NSUB_MODELS; m++) {
    const SubModel &sub = SUB_MODELS[m];
    fprintf(out, "%s\n {\"sub_model\": %s, \"keywords\": [", m == 0 ? "" : ",", json_text(sub.name).c_str());
    for (size_t q = 0; q < sub.keywords.size(); q++) {
      const Keyword &k = sub.keywords[q];
      const char *kind = k.number ? "number" : k.flag ? "switch" : "choice";
      std::string value;
      if (k.number) value = json_number(k.default_value);
      else if (k.flag) value = k.default_value != 0.0 ? "true" : "false";
      for (const Choice &c : k.choices)
        if (c.value == int(k.default_value)) value = json_text(c.name);
      fprintf(out, "%s\n  {\"name\": %s, \"kind\": \"%s\", \"meaning\": %s, \"required\": %s, \"default\": %s",
              q == 0 ? "" : ",", json_text(k.name).c_str(), kind, json_text(k.meaning).c_str(),
              k.required ? "true" : "false", k.required ? "null" : value.c_str());
      if (k.number)
        fprintf(out, ", \"range\": {\"min\": %s, \"max\": %s, \"min_included\": %s, \"max_included\": %s}",
                json_number(k.range.lo).c_str(), json_number(k.range.hi).c_str(), k.range.lo_included ? "true" : "false",
                k.range.hi_included ? "true" : "false");
      if (k.choice) {
        fprintf(out, ", \"choices\": [");
        for (size_t c = 0; c < k.choices.size(); c++) fprintf(out, "%s%s", c == 0 ? "" : ", ", json_text(k.choices[c].name).c_str());
        fprintf(out, "]");
      }
      fprintf(out, "}");
    }
    fprintf(out, "], \"history\": [");
    const UnitHistory &h = sub.history;
    for (int v = 0; v < h.count; v++)
      fprintf(out, "%s{\"name\": %s, \"offset\": %d, \"size\": %d}", v == 0 ? "" : ", ", json_text(h.values[v].name).c_str(),
              h.slots + h.values[v].offset, h.values[v].size);
    fprintf(out, "]}");
  }
  fprintf(out, "\n]\n");
}

namespace {

void set_default(const Keyword &k, DustSettings &s)
{
  if (k.number) s.*k.number = k.default_value;
  if (k.flag) s.*k.flag = k.default_value != 0.0;
  if (k.choice) s.*k.choice = int(k.default_value);
}

// the deck's `text` for keyword k into s, or stop with a message that names the keyword
void parse_value(Error *error, const Keyword &k, const char *text, DustSettings &s)
{
  const std::string got = std::string(", got '") + text + "'";
  if (k.number) {
    char *end = NULL;
    const double value = strtod(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(value))
      stop(error, keyword_error(k, "needs a finite number" + got));
    if (!in_range(k.range, value)) stop(error, keyword_error(k, range_text(k.range) + got));
    s.*k.number = value;
  } else if (k.flag) {
    if (strcmp(text, "on") == 0 || strcmp(text, "yes") == 0) s.*k.flag = true;
    else if (strcmp(text, "off") == 0 || strcmp(text, "no") == 0) s.*k.flag = false;
    else stop(error, keyword_error(k, "must be on or off" + got));
  } else {
    for (const Choice &c : k.choices)
      if (strcmp(text, c.name) == 0) {
        s.*k.choice = c.value;
        return;
      }
    stop(error, keyword_error(k, choices_text(k) + got));
  }
}

}  // namespace

/* ---------------------------------------------------------------------- */

PairGranDust::PairGranDust(LAMMPS *lmp)
    : PairGran(lmp), sliding_(NULL), rolling_(NULL), twisting_(NULL), nslots_(0), capacity_(0), loaded_calls_(-1), loaded_lastcall_(-1),
      dirty_(false), fix_energy_(NULL), settings_done_(false), profile_contacts_(0.0), profile_calls_(0.0),
      profile_wall_ns_(0.0), profile_wall_ticks_(0.0)
{
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const Keyword &k : SUB_MODELS[m].keywords) set_default(k, set_);
  std::memset(&params_, 0, sizeof(params_));
  std::memset(&block_, 0, sizeof(block_));
  for (int k = 0; k < N_PARTS; k++) profile_ticks_[k] = 0.0;
}

PairGranDust::~PairGranDust()
{
  // the energy accumulators outlive the pair style on purpose: a deck may switch modes
  // by re-issuing pair_style and keep summing into the same channels
  if (set_.profile) print_profile();
}

namespace {

// the reading a resistance's keywords select (dust_submodels.h, readings()): its switch, its law (the
// sliding friction, or rolling_twisting_friction for the torques) and the static springs' reset
const dust::Reading *reading_of(Error *error, bool on, int law, const DustSettings &s)
{
  const char *name = !on ? "off"
                     : law == FRICTION_KINETIC ? "kinetic"
                     : law == FRICTION_CDT ? "cdt"
                     : s.spring_reset == RESET_TOTAL ? "static-total"
                     : s.spring_reset == RESET_HISTORY ? "static-history"
                                                       : "static-elastic";
  const dust::Reading *r = dust::find_reading(name);
  if (!r) stop(error, std::string("internal: no reading '") + name + "' in dust_submodels.h");
  return r;
}

}  // namespace

/* ----------------------------------------------------------------------
   pair_style gran model dust youngs_modulus Y poisson_ratio NU surface_energy G
              damping_a A rolling_yield_length XI [keyword value ...]
------------------------------------------------------------------------- */

void PairGranDust::settings(int narg, char **arg)
{
  if (settings_done_) stop(error, "settings given twice");
  if (narg < 2 || strcmp(arg[0], "model") != 0 || strcmp(arg[1], "dust") != 0)
    error->all(FLERR, "this engine's pair_style gran knows only 'model dust' "
                      "(pair_style gran model dust ...); run built-in models with the stock liggghts");

  std::vector<const Keyword *> given;
  for (int iarg = 2; iarg < narg; iarg += 2) {
    const Keyword *k = find_keyword(arg[iarg]);
    if (!k) stop(error, unknown_text(arg[iarg]));
    if (iarg + 1 >= narg) stop(error, keyword_error(*k, "needs a value"));
    parse_value(error, *k, arg[iarg + 1], set_);
    given.push_back(k);
  }
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const Keyword &k : SUB_MODELS[m].keywords) {
      bool seen = false;
      for (const Keyword *g : given) seen = seen || g == &k;
      if (k.required && !seen)
        stop(error, keyword_error(k, std::string("is missing (required by the ") + SUB_MODELS[m].name +
                                         " sub-model: " + k.meaning + ")"));
    }

  const DustSettings &s = set_;
  dust::Material &mat = params_.m;
  mat.youngs = s.youngs_modulus;
  mat.poisson = s.poisson_ratio;
  mat.gamma = s.surface_energy;
  mat.damping_a = s.damping_a;
  mat.xi_yield = s.rolling_yield_length;
  mat.youngs *= s.youngs_modulus_factor;
  mat.spring_a = std::isnan(s.spring_damping) ? s.damping_a : s.spring_damping;
  mat.derive();
  mat.sliding_yield_per_a2 *= s.tangential_youngs_factor;   // Eq. 9
  mat.twisting_yield_per_a3 *= s.tangential_youngs_factor;  // Eq. 12
  // the static springs (dust_contact.h): the critical ones reach the yield values above at xi_crit
  if (s.sliding_stiffness == STIFFNESS_CRITICAL) mat.sliding_k_per_a = dust::critical_sliding_k_per_a(mat);
  if (s.twisting_stiffness == STIFFNESS_CRITICAL) mat.twisting_k_per_a3 = dust::critical_twisting_k_per_a3(mat);
  mat.sliding_k_per_a *= s.sliding_stiffness_factor;
  mat.twisting_k_per_a3 *= s.twisting_stiffness_factor;
  params_.kinetic_reg = s.kinetic_reg;
  const int torques = s.rolling_twisting_friction == FRICTION_AS_SLIDING ? s.friction : s.rolling_twisting_friction;
  sliding_ = reading_of(error, s.sliding, s.friction, s);
  rolling_ = reading_of(error, s.rolling, torques, s);
  twisting_ = reading_of(error, s.twisting, torques, s);

  register_history();
  // fix dust/history hands the slots' state to LIGGGHTS before fix contacthistory reads it: created
  // here, it comes before the fix contacthistory that PairGran::init_style creates
  if (!modify->find_fix_id(HISTORY_FIX_ID)) {
    const char *fixarg[] = {HISTORY_FIX_ID, "all", "dust/history"};
    modify->add_fix(3, const_cast<char **>(fixarg));
  }

  if (set_.energy) {
    Fix *existing = modify->find_fix_id(ENERGY_FIX_ID);
    if (!existing) {
      // fix dust_energy all property/atom dust_energy vector yes no no 0 ... 0 (one 0 per channel)
      std::vector<const char *> fixarg = {ENERGY_FIX_ID, "all", "property/atom", ENERGY_FIX_ID, "vector", "yes", "no", "no"};
      fixarg.insert(fixarg.end(), dust::N_CHANNELS, "0");
      modify->add_fix(int(fixarg.size()), const_cast<char **>(fixarg.data()));
      existing = modify->find_fix_id(ENERGY_FIX_ID);
    }
    if (!existing || strcmp(existing->style, "property/atom") != 0)
      stop(error, "fix 'dust_energy' exists but is not a property/atom");
    fix_energy_ = static_cast<FixPropertyAtom *>(existing);
    if (fix_energy_->size_peratom_cols != dust::N_CHANNELS)
      stop(error, "fix 'dust_energy' must have " + std::to_string(dust::N_CHANNELS) + " columns");
  }
  settings_done_ = true;
}

/* The contact history of the units in SUB_MODELS, slot by slot: LIGGGHTS numbers the values in the
   order they are added, so each is added at the slot its unit's offset gives (dust_submodels.h,
   namespace history), and units that leave a slot out, or claim one twice, stop every run at once. */
void PairGranDust::register_history()
{
  std::vector<std::string> names(dust::history::COUNT);
  std::vector<const char *> newtonflags(dust::history::COUNT, (const char *)NULL);
  for (int m = 0; m < NSUB_MODELS; m++) {
    const UnitHistory &h = SUB_MODELS[m].history;
    for (int v = 0; v < h.count; v++)
      for (int k = 0; k < h.values[v].size; k++) {
        const int slot = h.slots + h.values[v].offset + k;
        std::string name = h.values[v].name;
        if (h.values[v].size > 1) name += std::string("_") + "xyz"[k];
        if (slot < 0 || slot >= dust::history::COUNT || newtonflags[slot])
          stop(error, "internal: history slot " + std::to_string(slot) + " of '" + name +
                          "' is out of range or taken (dust_submodels.h)");
        names[slot] = name;
        newtonflags[slot] = h.values[v].newtonflag;
      }
  }
  for (int slot = 0; slot < dust::history::COUNT; slot++) {
    if (!newtonflags[slot])
      stop(error, "internal: no unit declares history slot " + std::to_string(slot) + " (dust_submodels.h)");
    if (add_history_value(names[slot], newtonflags[slot]) != slot)
      stop(error, "internal: history value '" + names[slot] + "' was not added at slot " + std::to_string(slot));
  }
}
/* ---------------------------------------------------------------------- */

void PairGranDust::init_style()
{
  PairGran::init_style();
  if (force->newton_pair) error->all(FLERR, "pair_style gran model dust needs 'newton off'");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "pair_style gran model dust needs atom_style sphere");
  if (set_.energy) {
    fix_energy_ = static_cast<FixPropertyAtom *>(modify->find_fix_id(ENERGY_FIX_ID));
    if (!fix_energy_) error->all(FLERR, "pair_style gran model dust: fix 'dust_energy' was deleted");
  }
}

bool PairGranDust::contact_match(const std::string mtype, const std::string model)
{
  return mtype == "model" && model == "dust";
}

int64_t PairGranDust::hashcode()
{
  return 0x64757374LL;  // "dust"
}

void *PairGranDust::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, "computeflag") == 0) return (void *)&computeflag_;
  return NULL;
}

/* Whether this step's E_POT and E_SPRING columns can be read by anything: on output steps
   (thermo, any dump, restart: output->next is the next of them, and the force computation of a
   step comes before its output), at the last step of a run (the input script may evaluate
   variables after it), and on every step if the deck has a fix outside a short list of fixes known
   not to read per-atom data between output steps (fix ave/time, print, halt, ... might). */
bool PairGranDust::state_columns_needed()
{
  const bigint step = update->ntimestep;
  if (step == output->next || step == update->laststep) return true;
  static const char *quiet[] = {"nve/sphere", "nve/sphere/dust", "nve/noforce", "nve", "viscous", "property/global",
                                "property/atom", "contacthistory", "gravity", "dust/history"};
  for (int k = 0; k < modify->nfix; k++) {
    const char *style = modify->fix[k]->style;
    bool known = false;
    for (unsigned q = 0; q < sizeof(quiet) / sizeof(quiet[0]); q++)
      if (strcmp(style, quiet[q]) == 0 || (strcmp(quiet[q], "contacthistory") == 0 && strncmp(style, quiet[q], 14) == 0))
        known = true;
    if (!known) return true;
  }
  return false;
}

namespace {

// time stamp counter for `profile on` (its ticks are turned into ns against the wall clock)
inline double ticks()
{
#if defined(__x86_64__) || defined(__i386__)
  return double(__rdtsc());
#else
  return double(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

}  // namespace

/* ---------------------------------------------------------------------- */

void PairGranDust::compute_force(int eflag, int vflag, int addflag)
{
  if (addflag) error->all(FLERR, "pair_style gran model dust does not support compute pair/gran/local");
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  if (!computeflag_ || !set_.forces) return;  // forces off: the benchmark floor (neighbour lists only)

  const bool real_step = shearupdate_ != 0;  // false while setup() recomputes forces: springs stay
  const bool energy = set_.energy && fix_energy_;
  const bool tally = energy && real_step;    // work is tallied on real steps only
  // E_POT and E_SPRING are the energy stored *now* (not cumulative like the work columns), and the
  // work columns get the work the contacts owe them: both only on steps where something can read
  // them (state_columns_needed()); on other steps the columns hold stale values that nothing reads
  const bool state = energy && (!real_step || state_columns_needed());
  const bool kinetic = sliding_->kinetic || rolling_->kinetic || twisting_->kinetic;
  params_.dt = update->dt;
  params_.quarter_dt = 0.25 * update->dt;
  const dust::Kernel kernel = dust::make_kernel(*sliding_, *rolling_, *twisting_, real_step, tally, state, kinetic);
  if (state) {
    double **e = fix_energy_->array_atom;
    for (int i = 0; i < atom->nlocal; i++) e[i][dust::E_POT] = e[i][dust::E_SPRING] = 0.0;
  }

  const bool profile = set_.profile;
  const std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
  double t0 = profile ? ticks() : 0.0;
  const double start = t0;
  // after a neighbour-list build, and in a run's setup (its build, or lists Neighbor::init renumbered)
  if (!real_step || neighbor->ncalls != loaded_calls_ || neighbor->lastcall != loaded_lastcall_) load_contacts();
  walk();
  dirty_ = true;
  if (profile) profile_ticks_[NEIGHBOUR_WALK] += ticks() - t0;

  // the contact law, a block of slots at a time
  for (int first = 0; first < nslots_; first += dust::BLOCK) {
    if (profile) t0 = ticks();
    gather(first, std::min(dust::BLOCK, nslots_ - first), kinetic);
    if (profile) profile_ticks_[GATHER] += ticks() - t0;
    for (int part = 0; part < dust::N_KERNEL_PARTS; part++) {
      if (profile) t0 = ticks();
      kernel.pass[part](params_, block_);
      if (profile) profile_ticks_[part] += ticks() - t0;
    }
    if (profile) t0 = ticks();
    scatter(first, state);
    if (profile) profile_ticks_[SCATTER] += ticks() - t0;
  }
  if (profile) {
    profile_contacts_ += nslots_ - free_slots_.size();
    profile_calls_ += 1.0;
    profile_state_calls_ += state ? 1.0 : 0.0;
    profile_wall_ticks_ += ticks() - start;
    profile_wall_ns_ += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - wall0).count();
  }
}

/* Each neighbour pair with its LIGGGHTS contact flag and history, in neighbour-list order (`pair`
   counts them): visit(i, j, pair, flag, history). load_contacts reads them, store_history writes them. */
template <class Visit>
void PairGranDust::for_each_pair_history(Visit visit)
{
  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **first_flag = listgranhistory->firstneigh;
  double **first_hist = listgranhistory->firstdouble;
  const int stride = dnum();
  int pair = 0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    for (int jj = 0; jj < numneigh[i]; jj++, pair++)
      visit(i, list->firstneigh[i][jj] & NEIGHMASK, pair, first_flag[i][jj], &first_hist[i][stride * jj]);
  }
}

/* After a neighbour-list build, and in every run's setup (Neighbor::init restarts the count of builds,
   so a count alone cannot tell a new list; LIGGGHTS's history is current there, store_history wrote it
   at the end of the last run): one slot per pair whose LIGGGHTS history is open (its flag set), in
   neighbour-list order, holding that history; every other pair is a candidate. No work is pending
   (store_history paid it). At most one slot per neighbour pair, so the arrays never grow until the
   next build. */
void PairGranDust::load_contacts()
{
  int npairs = 0;
  for (int ii = 0; ii < list->inum; ii++) npairs += list->numneigh[list->ilist[ii]];
  capacity_ = npairs + dust::BLOCK;
  slots_.assign(capacity_, ContactSlot());
  slot_state_.assign(capacity_, int(UNUSED));
  slot_of_pair_.assign(npairs, int(UNUSED));
  hist_.assign(size_t(dust::history::COUNT) * capacity_, 0.0);
  pending_.assign(size_t(dust::N_WORK_CHANNELS) * capacity_, 0.0);
  free_slots_.clear();
  candidates_.clear();
  freed_.clear();
  nslots_ = 0;
  for_each_pair_history([this](int i, int j, int pair, int &flag, double *h) {
    if (!flag) {
      candidates_.push_back(Candidate{pair, i, j});
      return;
    }
    const int s = new_slot(i, j, pair);
    for (int k = 0; k < dust::history::COUNT; k++) hist_[size_t(k) * capacity_ + s] = h[k];
  });
  loaded_calls_ = neighbor->ncalls;
  loaded_lastcall_ = neighbor->lastcall;
  dirty_ = false;
}

int PairGranDust::new_slot(int i, int j, int pair)
{
  int s = nslots_;
  if (!free_slots_.empty()) {
    s = free_slots_.back();
    free_slots_.pop_back();
  } else {
    nslots_++;
  }
  slots_[s].i = i;
  slots_[s].j = j;
  slots_[s].pair = pair;
  slot_state_[s] = TOUCHING;
  slot_of_pair_[pair] = s;
  return s;  // its history and pending work are zero: store_history and scatter leave freed slots so
}

/* Which pairs without a slot touch this step (delta > 0, Eq. 1): each is a new contact and gets a
   slot, in neighbour-list order (so that the slots, and with them the order in which the forces
   are summed, are those of a walk over every pair). The pairs whose contact broke last step join
   the candidates first, in that order too. */
void PairGranDust::walk()
{
  if (!freed_.empty()) {
    const auto by_pair = [](const Candidate &a, const Candidate &b) { return a.pair < b.pair; };
    std::sort(freed_.begin(), freed_.end(), by_pair);
    merged_.resize(candidates_.size() + freed_.size());
    std::merge(candidates_.begin(), candidates_.end(), freed_.begin(), freed_.end(), merged_.begin(), by_pair);
    candidates_.swap(merged_);
    freed_.clear();
  }
  const double *x = atom->x[0];  // LIGGGHTS's per-atom arrays are contiguous: atom i at 3 i
  const double *radius = atom->radius;
  Candidate *candidate = candidates_.data();
  const int n = int(candidates_.size());
  int kept = 0;
  for (int k = 0; k < n; k++) {
    const Candidate c = candidate[k];
    const double *xi = x + 3 * c.i, *xj = x + 3 * c.j;
    const double del[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
    const double radsum = radius[c.i] + radius[c.j];
    if (rsq < radsum * radsum) new_slot(c.i, c.j, c.pair);
    else candidate[kept++] = c;
  }
  candidates_.resize(kept);
}

/* slots first .. first + count - 1 into block_: each contact's x_i - x_j, r^2, radii and the grains'
   velocities (masses for the kinetic law), and pointers to their history and pending work. A contact
   whose grains no longer touch (delta <= 0) broke this step: it owes its last work, then is freed
   (scatter). */
void PairGranDust::gather(int first, int count, bool kinetic)
{
  const double *x = atom->x[0], *v = atom->v[0], *omega = atom->omega[0];  // contiguous: atom i at 3 i
  const double *radius = atom->radius, *rmass = atom->rmass;
  dust::ContactBlock &b = block_;
  const ContactSlot *slot = &slots_[first];
  int *state = &slot_state_[first];
  b.count = count;
  b.nbroken = 0;
  for (int k = 0; k < dust::history::COUNT; k++) b.hist[k] = &hist_[size_t(k) * capacity_ + first];
  for (int ch = 0; ch < dust::N_WORK_CHANNELS; ch++) b.pending[ch] = &pending_[size_t(ch) * capacity_ + first];
  // an unused slot keeps its last pair's grains: finite numbers, whose results nothing uses
  for (int c = 0; c < count; c++) {
    const int i = slot[c].i, j = slot[c].j;
    const double *xi = x + 3 * i, *xj = x + 3 * j;
    const double del[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
    const double radi = radius[i], radj = radius[j];
    const double radsum = radi + radj;
    if (state[c] == TOUCHING && !(rsq < radsum * radsum)) state[c] = BROKEN;
    const double *vi = v + 3 * i, *vj = v + 3 * j, *wi = omega + 3 * i, *wj = omega + 3 * j;
    b.del.put(c, dust::Vec3{del[0], del[1], del[2]});
    b.rsq[c] = rsq;
    b.rad_i[c] = radi;
    b.rad_j[c] = radj;
    b.touching[c] = state[c] == TOUCHING;
    b.active[c] = state[c] != UNUSED;
    b.nbroken += state[c] != TOUCHING;
    b.v_rel.put(c, dust::Vec3{vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]});
    b.lever_w.put(c, dust::Vec3{radi * wi[0] + radj * wj[0], radi * wi[1] + radj * wj[1], radi * wi[2] + radj * wj[2]});
    b.w_rel.put(c, dust::Vec3{wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]});
    if (kinetic) {
      b.mass_i[c] = rmass[i];
      b.mass_j[c] = rmass[j];
    }
  }
}

// a slot's pending work, half to each of its grains (a ghost grain's half is its own rank's)
void PairGranDust::pay_pending(int s, double **energy, int nlocal)
{
  const int i = slots_[s].i, j = slots_[s].j;
  for (int ch = 0; ch < dust::N_WORK_CHANNELS; ch++) {
    double &owed = pending_[size_t(ch) * capacity_ + s];
    energy[i][ch] += owed;
    if (j < nlocal) energy[j][ch] += owed;
    owed = 0.0;
  }
}

/* block_'s results back, slot by slot: forces and torques onto both grains, and on steps whose
   energy columns can be read (state) the pending work and each grain's half of the stored energies.
   A contact that broke this step pays its work and frees its slot. */
void PairGranDust::scatter(int first, bool state)
{
  double *f = atom->f[0], *torque = atom->torque[0];  // contiguous: atom i at 3 i
  double **energy = fix_energy_ && set_.energy ? fix_energy_->array_atom : NULL;
  const int nlocal = atom->nlocal;
  const dust::ContactBlock &b = block_;
  for (int c = 0; c < b.count; c++) {
    const int s = first + c;
    const int i = slots_[s].i, j = slots_[s].j;
    if (slot_state_[s] != TOUCHING) {
      if (slot_state_[s] == BROKEN) {  // its work paid, its history already zero (the kernel)
        if (energy) pay_pending(s, energy, nlocal);
        slot_state_[s] = UNUSED;
        slot_of_pair_[slots_[s].pair] = UNUSED;
        free_slots_.push_back(s);
        freed_.push_back(Candidate{slots_[s].pair, i, j});  // a candidate again from the next walk
      }
      continue;
    }
    double *fi = f + 3 * i, *ti = torque + 3 * i;
    fi[0] += b.f_i.x[c];
    fi[1] += b.f_i.y[c];
    fi[2] += b.f_i.z[c];
    ti[0] += b.t_i.x[c];
    ti[1] += b.t_i.y[c];
    ti[2] += b.t_i.z[c];
    const bool j_local = j < nlocal;
    if (j_local) {
      double *fj = f + 3 * j, *tj = torque + 3 * j;
      fj[0] -= b.f_i.x[c];
      fj[1] -= b.f_i.y[c];
      fj[2] -= b.f_i.z[c];
      tj[0] += b.t_j.x[c];
      tj[1] += b.t_j.y[c];
      tj[2] += b.t_j.z[c];
    }
    if (state) {
      pay_pending(s, energy, nlocal);
      energy[i][dust::E_POT] += 0.5 * b.potential[c];
      energy[i][dust::E_SPRING] += 0.5 * b.e_spring[c];
      if (j_local) {
        energy[j][dust::E_POT] += 0.5 * b.potential[c];
        energy[j][dust::E_SPRING] += 0.5 * b.e_spring[c];
      }
    }
    if (evflag)
      ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, b.f_i.x[c], b.f_i.y[c], b.f_i.z[c], b.del.x[c], b.del.y[c], b.del.z[c]);
  }
}

/* The slots' state into LIGGGHTS's neighbour-list history and flags (a pair without a slot: flag 0,
   history 0), and all pending work into the energy columns. */
bool PairGranDust::store_history()
{
  if (!dirty_ || loaded_calls_ < 0 || !list || !listgranhistory) return false;
  double **energy = fix_energy_ && set_.energy ? fix_energy_->array_atom : NULL;
  const int nlocal = atom->nlocal;
  if (energy)
    for (int s = 0; s < nslots_; s++)
      if (slot_state_[s] != UNUSED) pay_pending(s, energy, nlocal);
  for_each_pair_history([this](int, int, int pair, int &flag, double *h) {
    const int s = slot_of_pair_[pair];
    const bool open = s >= 0 && slot_state_[s] == TOUCHING;
    flag = open;
    for (int k = 0; k < dust::history::COUNT; k++) h[k] = open ? hist_[size_t(k) * capacity_ + s] : 0.0;
  });
  dirty_ = false;
  return true;
}

/* `profile on`: each part's time per contact-step and its share of the contact loop, at the end of
   the run (benchmarks/engine_profile.py reads these lines). */
void PairGranDust::print_profile()
{
  if (profile_contacts_ <= 0.0 || profile_wall_ticks_ <= 0.0) return;
  const double ns_per_tick = profile_wall_ns_ / profile_wall_ticks_;
  double parts_ticks = 0.0;
  for (int k = 0; k < N_PARTS; k++) parts_ticks += profile_ticks_[k];
  for (int where = 0; where < 2; where++) {
    FILE *out = where == 0 ? screen : logfile;
    if (!out || comm->me != 0) continue;
    fprintf(out, "dust profile: %.0f contact-steps in %.0f calls, %.3f ns per contact-step in the pair style\n",
            profile_contacts_, profile_calls_, profile_wall_ns_ / profile_contacts_);
    fprintf(out, "dust profile: %.0f of the calls evaluated the stored energies and paid the pending work\n",
            profile_state_calls_);
    for (int k = 0; k < N_PARTS; k++) {
      const char *name = k < dust::N_KERNEL_PARTS ? dust::part_name(k)
                         : k == NEIGHBOUR_WALK    ? "neighbour walk"
                         : k == GATHER            ? "gather"
                                                  : "scatter";
      fprintf(out, "dust profile part: %-16s %8.3f ns per contact-step %6.2f %%\n", name,
              profile_ticks_[k] * ns_per_tick / profile_contacts_, 100.0 * profile_ticks_[k] / profile_wall_ticks_);
    }
    fprintf(out, "dust profile part: %-16s %8.3f ns per contact-step %6.2f %%\n", "timers",
            (profile_wall_ticks_ - parts_ticks) * ns_per_tick / profile_contacts_,
            100.0 * (profile_wall_ticks_ - parts_ticks) / profile_wall_ticks_);
  }
}
