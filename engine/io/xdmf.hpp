#pragma once
// The XDMF sidecar of a run file: an XML index (XDMF 2) that lets ParaView's Xdmf reader open
// the frames as a time series without copying them. Layout read off the dataset paths
// (docs/hdf5.md, "ParaView"): balls are points, meshes and plane patches are triangles, bodies
// and clumps are points at their pose, cables are lines.
#include <string>
#include <vector>

#include "engine/io/h5file.hpp"

namespace scree::io {

/// The XDMF text for a run file's frames: one temporal collection whose steps are spatial
/// collections of the grids each frame holds; the datasets are referenced as
/// `<h5_name>:/frames/<k>/pos` and so on, so the sidecar must sit beside the run file.
std::string xdmf_text(const std::vector<CatalogFrame>& frames, const std::string& h5_name);

}  // namespace scree::io
