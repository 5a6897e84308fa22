#pragma once
// The contact-model registry: one row per model with its parameter schema. The Lua validator,
// `scree help`, the HDF5 metadata and the docs all read these rows.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace scree {

/// One parameter a model takes in w:contact{...}.
struct ParamSpec {
  std::string_view name;
  std::string_view unit;
  double lo, hi;          ///< accepted range (inclusive)
  std::string_view deflt;  ///< what happens when it is not given
  std::string_view doc;
};

/// A registry row.
struct ContactModelInfo {
  std::string_view name;
  std::string_view doc;
  std::vector<ParamSpec> params;
  std::vector<std::string_view> material_props;  ///< material properties the model reads
  int history_size;                               ///< doubles of per-contact history
};

/// All registered contact models, in registry order (the order is the model index).
const std::vector<ContactModelInfo>& contact_models();
/// The index of a model by name; throws scree::Error listing the registered names if unknown.
std::int32_t contact_model_index(const std::string& name);

}  // namespace scree
