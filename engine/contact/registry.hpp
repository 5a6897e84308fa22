#pragma once
// The contact-model registry: the row types of the contact-model table
// (engine/contact/model_table.hpp, one row per model) and the functions generated from it. The
// force dispatch, the Lua validator, `scree help`, the docs and the World all read these rows.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "engine/contact/lanes.hpp"
#include "engine/contact/params.hpp"

namespace scree {

struct Material;
struct ContactFrame;
struct ContactHistory;
struct ContactAux;
struct ContactResult;
namespace io {
class ByteWriter;
class ByteReader;
}  // namespace io

/// How a w:contact parameter is written.
enum class ParamKind : std::uint8_t {
  number,  ///< a number in the range
  ratios,  ///< { viscous = z } or { viscous = { normal = zn, shear = zs } }: two numbers in the range
  choice,  ///< one of two names; the first is the default
};

/// One w:contact parameter, whichever models take it, and the ContactSpec field it sets: `opt`
/// (a number that may be left unset) or `value` (a number), `value` and `value2` (ratios: the
/// normal and the shear part) or `flag` (a choice: true for choices[1]); the others are nullptr.
struct ContactParam {
  std::string_view key;
  std::string_view unit;
  ParamKind kind;
  double lo, hi;          ///< accepted range (numbers and ratios)
  bool lo_open, hi_open;  ///< exclusive bounds
  std::string_view doc;   ///< what it is; each model's row says what it does there
  std::optional<double> ContactSpec::*opt;
  double ContactSpec::*value;
  double ContactSpec::*value2;
  bool ContactSpec::*flag;
  std::array<std::string_view, 2> choices;
  void (*resolve)(const ContactSpec& s, PairParams& p);  ///< its effect on the resolved pair
};

/// A parameter as one model takes it.
struct ParamSpec {
  const ContactParam* param;
  std::string_view deflt;  ///< what happens when it is not given
  std::string_view doc;    ///< what it does in this model
};

/// A material property a model reads, with the check a pair's two materials must pass.
struct MaterialInput {
  std::string_view name;          ///< the Material field
  std::string_view need;          ///< as the error names it, e.g. "poisson in [0, 0.5)"
  bool (*ok)(const Material& m);  ///< nullptr: any value will do
};

/// A row of the contact-model table.
struct ContactModelInfo {
  std::string_view name;
  std::string_view doc;
  /// The force on body i. `aux` is the contact's ContactAux when `needs_aux`, else nullptr.
  ContactResult (*force)(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux* aux);
  /// nullptr, or the same force for four contacts at once (lanes.hpp), which the ball-ball loop
  /// uses; `shear` is ContactHistory::shear. A model with extra history (needs_aux) has none.
  void (*lanes)(const FrameOf<Lanes>& f, const ParamsOf<Lanes>& p, V3<Lanes>& shear, ResultOf<Lanes>& r);
  std::span<const ParamSpec> params;     ///< what w:contact may give, in documentation order
  bool needs_aux;                        ///< keeps a ContactAux per contact besides its ContactHistory
  std::span<const MaterialInput> reads;  ///< the material properties it reads
  bool needs_stiffness;                  ///< the pair must have kn > 0 and ks > 0 (from its materials or w:contact)
  /// Critical step, spring rule sqrt(m/kn): nullptr, or how much stiffer than kn the normal
  /// spring can get, as sqrt(k_max/kn); the step is divided by it.
  double (*stiffening)(const PairParams& p);
  /// nullptr, or the critical step of a ball of `radius` made of `m`; it replaces the spring rule
  /// for the balls of every material that has a pair of this model.
  double (*ball_step)(const Material& m, double radius);
  /// nullptr, or a check across the parameters of a spec (and of values the model cannot use):
  /// what is wrong, or empty.
  std::string (*conflict)(const ContactSpec& s);
};

/// All registered contact models, in table order: the order is the model index, and row 0 is the
/// model of a pair that has no w:contact entry.
std::span<const ContactModelInfo> contact_models();
/// The index of a model by name; throws scree::Error listing the registered names if unknown.
std::int32_t contact_model_index(const std::string& name);
/// Every w:contact parameter of any model, in documentation order.
std::span<const ContactParam* const> contact_params();
/// A parameter by key; nullptr if no model takes it.
const ContactParam* find_contact_param(std::string_view key);
/// The range of a parameter as the docs write it: "> 0", "(0, 1]", "\"overlap\" or \"force\"".
std::string param_range_text(const ContactParam& p);
// ---- w:contact's parameters (the Lua binding loops over contact_params())

/// The part of a ratios parameter.
enum class RatioPart { normal, shear };

/// Throws scree::Error ("contact: model 'M' does not take K (it takes: ...)") unless the model
/// named `model` takes `key`; an unknown model is named like contact_model_index does.
void require_model_param(const std::string& model, std::string_view key);
/// Set a number parameter (a ratios one: both parts). Throws scree::Error, with the Lua
/// validator's texts, on an unknown key, a key of another kind or a value out of range.
void apply_contact_param(ContactSpec& s, std::string_view key, double value);
/// Set one part of a ratios parameter.
void apply_contact_param(ContactSpec& s, std::string_view key, RatioPart part, double value);
/// Set a choice parameter by name.
void apply_contact_param(ContactSpec& s, std::string_view key, std::string_view value);
/// The checks across the parameters of the spec's model; throws scree::Error ("contact: ...").
void check_contact_spec(const ContactSpec& s);

/// Resolve an explicit entry: `p` holds the materials' defaults; sets the model index, then
/// every parameter's effect (all of them, whichever the model reads).
void resolve_contact_spec(const ContactSpec& s, PairParams& p);

// ---- storage

/// A pair-table entry into a checkpoint: the materials, the model, then every parameter's field
/// in contact_params() order.
void save_contact_spec(io::ByteWriter& w, const ContactSpec& s);
/// The entry save_contact_spec wrote.
ContactSpec load_contact_spec(io::ByteReader& r);
/// A pair-table entry as the HDF5 `pairs` metadata writes it: "model=M", then every parameter
/// as key=value in contact_params() order (a number left unset is left out, ratios are
/// key_normal= key_shear=, a choice is its name); numbers read back exactly.
std::string contact_spec_text(const ContactSpec& s);
/// The entry of a contact_spec_text line (the materials stay -1); throws scree::Error on a key
/// it does not know.
ContactSpec read_contact_spec_text(std::string_view text);

// ---- what the World asks of a pair's model (World::critical_step, the neighbour-list build)

/// How much stiffer than kn the pair's normal spring can get, sqrt(k_max/kn): the spring rule's
/// step sqrt(m/kn) is divided by it (1 for most models).
double normal_stiffening(const PairParams& p);
/// Throws scree::Error naming the pair, its model and what is missing unless materials a and b
/// (and the pair's resolved kn and ks) have what the pair's model reads.
void check_model_inputs(const PairParams& p, const Material& a, const Material& b);
/// The ball rule of the pair's model as one bit (0: it has none). A material whose pairs have
/// ball rules gives its balls the smallest of those steps instead of the spring rule's.
std::uint32_t ball_rule(const PairParams& p);
/// The critical step of a ball of `radius` made of `m` under the ball rules `rules` (not 0).
double ball_rule_step(std::uint32_t rules, const Material& m, double radius);
/// Whether the named model keeps a ContactAux per contact (false for an unknown name).
bool model_needs_aux(std::string_view model);

}  // namespace scree
