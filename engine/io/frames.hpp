#pragma once
// What a World puts into its run file: a ball snapshot /frames/<k> of every field the field table
// flags for frames, the walls and bodies of that frame in /walls/<k> and /bodies/<k>, and the
// material and pair tables in /meta (docs/hdf5.md).
#include "engine/io/h5file.hpp"

namespace scree {

class World;

namespace io {

/// Write frame k: time, step and every ball field flagged kFieldFrame (Vec3 and double fields as
/// float64, integer fields as int64, with their units) and each ball's clump id; the planes (with
/// a square patch each) and meshes (vertices at their pose) as /walls/<k>; bodies, clumps and
/// cables as /bodies/<k>; flushes the file. Returns k.
int write_frame(H5Run& f, const World& w);

/// Write /meta materials (one line per material with its properties), pairs (one line per
/// w:contact entry) and dt, replacing earlier values; dt is recomputed first if it is due.
void write_tables_meta(H5Run& f, World& w);

}  // namespace io
}  // namespace scree
