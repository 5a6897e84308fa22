#pragma once
// The World facade: the C++ API that lua/ and the tests use. It owns the state and runs the
// step as a list of named, timed phases (DESIGN §4, docs/architecture.md).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <random>
#include <string>
#include <vector>

#include "engine/collision/neighbors.hpp"
#include "engine/contact/bond.hpp"
#include "engine/contact/frame.hpp"
#include "engine/core/timer.hpp"
#include "engine/core/types.hpp"
#include "engine/dynamics/clump.hpp"
#include "engine/dynamics/rigid_body.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/state/balls.hpp"
#include "engine/state/materials.hpp"
#include "engine/state/walls.hpp"
#include "engine/walls/mesh_wall.hpp"

namespace scree {

/// An allocator whose construct() default-initialises: Eigen vectors stay uninitialised, so the
/// pages of a large buffer are only mapped where something is written.
template <class T>
struct NoInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = NoInitAllocator<U>;
  };
  NoInitAllocator() = default;
  template <class U>
  NoInitAllocator(const NoInitAllocator<U>&) {}
  template <class U>
  void construct(U* p) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
};

/// Options of scree.world{...}.
struct WorldOptions {
  Vec3 gravity{0, 0, -9.81};
  bool dt_auto = true;       ///< dt = safety * critical step
  double dt = 0;             ///< fixed step when !dt_auto, s
  double safety = 0.8;       ///< safety factor on the critical step
  std::uint64_t seed = 1;    ///< seed of the world's random generator
  double skin = -1;          ///< Verlet skin, m; < 0: 0.1 x the mean ball diameter at the first build
  double max_overlap = 0.5;  ///< stop when an overlap exceeds this fraction of the smaller radius
  bool energy = false;       ///< track the dissipated-energy terms from step 0
};

/// Arguments of w:ball{...}.
struct BallSpec {
  Vec3 pos = Vec3::Zero();
  double radius = 0;
  std::int32_t material = -1;
  Vec3 vel = Vec3::Zero();
  Vec3 spin = Vec3::Zero();
};

/// Arguments of w:mesh{...}: a mesh placed with its local origin at `pos`, turned by `orientation`.
struct MeshSpec {
  std::shared_ptr<const TriMesh> mesh;
  std::string name = "triangles";
  std::int32_t material = 0;
  Vec3 pos = Vec3::Zero();               ///< world position of the mesh frame's origin, m
  Quat orientation = Quat::Identity();   ///< mesh frame -> world
  Vec3 vel = Vec3::Zero();               ///< prescribed velocity, m/s
  Vec3 spin = Vec3::Zero();              ///< prescribed angular velocity, rad/s (world)
  std::optional<Vec3> center;            ///< world point the spin turns about (default: bounding-box centre)
  bool contact = true;                   ///< false: a virtual mesh (no contacts), e.g. a measure's volume
};

/// Arguments of w:body{...}.
struct BodySpec {
  std::vector<std::int32_t> walls;  ///< mesh indices; the body's reference frame is their mesh frame
  double mass = 0;                  ///< kg; with `density` and a closed mesh, computed when 0
  double density = 0;               ///< kg/m^3: mass, cg and inertia from the closed meshes
  std::optional<Vec3> cg;           ///< centre of gravity, reference frame (world if no walls)
  std::optional<Mat3> inertia;      ///< about the cg, reference frame, kg m^2
  Vec3 vel = Vec3::Zero();
  Vec3 spin = Vec3::Zero();
  Locks locks;
};

/// A body in the world: a rigid body plus the meshes it carries.
struct Body {
  RigidBody rb;
  Vec3 cg_local = Vec3::Zero();  ///< centre of gravity in the reference (mesh) frame
  std::vector<std::int32_t> walls;
  std::int64_t id = 0;
  Vec3 contact_force = Vec3::Zero(), contact_torque = Vec3::Zero();  ///< from the balls, last step
  Vec3 to_world(const Vec3& x_local) const { return rb.pos() + rb.orientation() * (x_local - cg_local); }
};

/// Arguments of w:clump{...}.
struct ClumpSpec {
  std::int32_t tmpl = -1;               ///< template index
  Vec3 pos = Vec3::Zero();              ///< world position of the union's centroid, m
  Quat orientation = Quat::Identity();  ///< template frame -> world
  std::int32_t material = -1;
  Vec3 vel = Vec3::Zero();
  Vec3 spin = Vec3::Zero();             ///< world frame, rad/s
  double scale = 1;                     ///< the template's lengths times this
};

/// A clump in the world: a rigid body whose member spheres are ordinary ball rows (owner = its
/// index). Collision sees the members; their forces reduce onto the clump.
struct Clump {
  RigidBody rb;
  std::int32_t tmpl = -1;
  std::vector<std::int32_t> slots;  ///< member ball slots (stable across reorders)
  std::vector<Vec3> local;          ///< member centres relative to the centroid, template frame
  std::int64_t id = 0;
  Vec3 unbalanced = Vec3::Zero();   ///< resultant of contacts and weight in the last step (no damping), N
  bool alive() const { return !slots.empty(); }  ///< false once deleted
};

/// Arguments of w:cable{...}.
struct CableSpec {
  std::int32_t body = -1;
  Vec3 hitch = Vec3::Zero();   ///< on the body, reference frame
  Vec3 anchor = Vec3::Zero();  ///< world
  double stiffness = 0;        ///< N/m
  double speed = 0;            ///< reel-in speed, m/s
  double damping = 0;          ///< critical-damping ratio zeta of a dashpot beside the spring (with the body's mass)
};

/// The energy budget (w:energy()). friction, damping and boundary accumulate from the moment
/// tracking started; kinetic + gravity + strain + friction + damping - boundary stays constant.
struct Energy {
  double kinetic = 0;   ///< translational + rotational, J
  double gravity = 0;   ///< potential -m g.x, J (zero at the origin)
  double strain = 0;    ///< elastic energy stored in contact springs, J
  double friction = 0;  ///< dissipated by Coulomb slip, J
  double damping = 0;   ///< dissipated by dashpots and local damping, J
  double boundary = 0;  ///< work done on the system by moving walls and reeling cables, J
  bool tracking = false;
};

/// What limits the automatic time step.
struct CriticalStep {
  double dt = kInf;            ///< critical step without the safety factor, s
  std::int64_t ball_id = -1;   ///< the limiting ball
  std::int32_t material = -1;  ///< its material
  std::int32_t other = -1;     ///< the material of the stiffest contact it can make
  bool rotational = false;     ///< limited by the rotational (shear) mode
  double stiffness = 0;        ///< that contact's stiffness, N/m
  std::int32_t body = -1;      ///< limited by the cables of this body instead
  std::int64_t bond = -1;      ///< limited by this bond (its stiffness added to the pair's contact)
};

/// A callback schedule: every `steps` steps, or every `time` seconds of simulated time.
struct Schedule {
  std::int64_t steps = 0;
  double time = 0;
};

/// The simulated world.
class World {
 public:
  explicit World(const WorldOptions& opt);

  // materials and the pair table
  std::int32_t add_material(const Material& m);
  void set_contact(const ContactSpec& spec);
  MaterialTable& materials() { return mats_; }
  const MaterialTable& materials() const { return mats_; }

  // balls
  Handle add_ball(const BallSpec& spec);
  /// The current row of a ball; throws scree::Error naming the ball if the handle is stale.
  std::size_t row(Handle h) const;
  bool alive(Handle h) const;
  /// The handle of the ball in a row.
  Handle handle_of_row(std::size_t row) const;
  /// The current handle of a slot (e.g. a clump member's).
  Handle handle_of_slot(std::int32_t slot) const { return Handle{slot, gen_of_slot_[static_cast<std::size_t>(slot)]}; }
  /// Remove a ball at the start of the next step.
  void delete_ball(Handle h);
  /// A ball's share of mass: its own for a free ball; for a clump member the clump's (union) mass
  /// split over its members in proportion to their sphere masses, so members sum to the clump.
  double mass_share(std::size_t row) const;
  /// Give a ball another material; its mass and inertia follow the new density.
  void set_ball_material(Handle h, std::int32_t material);
  Balls& balls() { return balls_; }
  const Balls& balls() const { return balls_; }
  /// Call after writing ball state directly: invalidates the cached forces and dt, and the
  /// neighbour list too when positions or radii changed (`geometry`).
  void touch_balls(bool geometry = true) {
    forces_valid_ = false;
    if (geometry) list_valid_ = false;
    dt_dirty_ = true;
  }

  // walls
  std::size_t add_plane(const Vec3& point, const Vec3& normal, std::int32_t material, const Vec3& vel = Vec3::Zero());
  std::vector<Plane>& planes() { return planes_; }
  const std::vector<Plane>& planes() const { return planes_; }

  // clumps
  std::size_t add_clump_template(const ClumpTemplate& t);
  std::size_t add_clump(const ClumpSpec& spec);
  const std::vector<ClumpTemplate>& clump_templates() const { return templates_; }
  std::vector<Clump>& clumps() { return clumps_; }
  const std::vector<Clump>& clumps() const { return clumps_; }
  /// Call after writing a clump's state directly: moves its members.
  void touch_clumps();
  /// Remove a clump and its members at the start of the next step (its index stays taken).
  void delete_clump(std::size_t k);

  // bonds (world_bonds.cpp)
  /// Bond two balls that touch (or are within spec.gap); returns the bond id.
  std::int64_t add_bond(Handle a, Handle b, const BondSpec& spec);
  /// Bond every pair that touches within spec.gap (of `group` only, when given) and is not
  /// bonded yet; returns the number of new bonds.
  std::size_t bond_all(const BondSpec& spec, const std::vector<Handle>* group = nullptr);
  /// The intact bonds, in ascending id.
  const std::vector<Bond>& bonds() const { return bonds_; }
  /// An intact bond by id, or nullptr when it broke or was removed with a ball.
  const Bond* find_bond(std::int64_t id) const;
  const std::vector<BondBreak>& bond_breaks() const { return bond_breaks_; }
  /// Strain energy released by broken bonds since energy tracking started, J (in Energy::damping).
  double bond_energy_released() const { return bond_released_; }

  // meshes, bodies, cables, measures
  std::size_t add_mesh(const MeshSpec& spec);
  std::size_t add_body(const BodySpec& spec);
  std::size_t add_cable(const CableSpec& spec);
  std::size_t add_measure(std::int32_t mesh);
  std::vector<MeshWall>& meshes() { return meshes_; }
  const std::vector<MeshWall>& meshes() const { return meshes_; }
  std::vector<Body>& bodies() { return bodies_; }
  const std::vector<Body>& bodies() const { return bodies_; }
  std::vector<Cable>& cables() { return cables_; }
  const std::vector<Cable>& cables() const { return cables_; }
  /// A measure, evaluated now if the state moved on since its last evaluation.
  const Measure& measure(std::size_t k);
  /// Call after writing a body's state directly.
  void touch_bodies() {
    forces_valid_ = false;
    list_valid_ = false;
    sync_meshes();
  }
  /// Number of touching ball-mesh contacts.
  std::size_t mesh_contact_count() const { return mesh_contacts_.size(); }

  // time stepping
  /// Advance one step.
  void step();
  /// Advance n steps, running callbacks and the progress hook.
  void run_steps(std::int64_t n);
  /// Advance until the simulated time has grown by `duration`.
  void run_time(double duration);
  /// Settle until the mean unbalanced-force ratio drops below `ratio`; returns the steps taken.
  std::int64_t solve(double ratio, std::int64_t max_steps);
  /// Register a callback; returns its index.
  int every(const Schedule& s, std::function<void()> fn);
  /// Called about once a second of wall time while running (progress output).
  std::function<void(std::int64_t done, std::int64_t total)> progress;

  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  /// The current step (recomputed first if dt is automatic and something changed).
  double dt();
  void set_dt(double dt);
  void set_dt_auto(double safety);
  bool dt_auto() const { return opt_.dt_auto; }
  double safety() const { return opt_.safety; }
  const Vec3& gravity() const { return opt_.gravity; }
  /// Change gravity from the next step (an inclined bed: gravity turned about y). The energy
  /// budget's gravity term then refers to the new field.
  void set_gravity(const Vec3& g) { opt_.gravity = g; }
  std::uint64_t seed() const { return opt_.seed; }
  /// The critical step of the stiffest contact each ball can make (thesis eq. 2.2.1).
  CriticalStep critical_step();

  // measures
  Energy energy();
  void enable_energy();
  /// Mean unbalanced force over mean contact force (PFC's ratio); infinite when nothing touches, 0 with no balls.
  double unbalanced_ratio() const;
  /// Number of touching ball-ball and ball-wall contacts.
  std::size_t contact_count() const;
  /// Number of touching ball-ball contacts.
  std::size_t ball_contact_count() const;
  std::size_t pair_count() const { return pairs_.size(); }
  std::int64_t neighbor_builds() const { return builds_; }
  const PhaseTimes& phase_times() const { return times_; }
  double skin() const { return skin_; }
  std::mt19937_64& rng() { return rng_; }
  std::int64_t next_id() { return next_id_++; }

  /// Hash of the state bits (positions, velocities, spins, forces, histories) for determinism tests.
  std::uint64_t state_hash() const;

  /// Save the complete state (balls, materials and pair table, walls, meshes, bodies, cables,
  /// measures, clumps, contact lists and histories, energy terms, the random generator) so that
  /// a restored world continues bit for bit. Callbacks (Lua functions) are not saved.
  /// `scene`: tags naming what the state holds, compared by restore (io::SceneTags).
  void checkpoint(const std::string& path, const io::SceneTags& scene = {}) const;
  /// A world from a checkpoint; throws scree::Error for another version or a damaged file, and,
  /// when `expect` is given, for a file saved with other scene tags (naming the keys that differ).
  static std::unique_ptr<World> restore(const std::string& path, const io::SceneTags* expect = nullptr);

 private:
  void apply_edits();
  void update_neighbors(bool force);
  void compute_forces(double dt_history);
  void integrate_first_half(double dt);
  void integrate_second_half(double dt);
  void check_state();
  void run_callbacks();
  void recompute_dt();
  // meshes, bodies and cables (world_bodies.cpp)
  void sync_meshes();
  void move_meshes_and_bodies(double dt);
  void finish_bodies(double dt);
  void build_mesh_candidates();
  void mesh_forces(double dt_history);
  void body_loads(double dt_history);
  double mesh_displacement() const;
  // bonds (world_bonds.cpp)
  void bond_forces(double dt_history);
  void remove_dead_bonds();
  void bond_critical_step(CriticalStep& best, const std::vector<double>& kn_max, const std::vector<double>& ks_max,
                          const std::vector<double>& damp_n, const std::vector<double>& damp_s) const;
  double bond_strain() const;
  // clumps (world_clumps.cpp)
  double move_clumps(double dt, bool first_half);
  void place_members(Clump& c, bool positions);
  void clump_loads();
  void clump_damping(double dt_history);
  // checkpoints (world_checkpoint.cpp)
  void save_state(std::vector<unsigned char>& out) const;
  void load_state(const std::vector<unsigned char>& in, const std::string& what);

  WorldOptions opt_;
  MaterialTable mats_;
  Balls balls_;
  std::vector<Plane> planes_;

  // handles: slot -> row, generation, and what happened to deleted balls
  std::vector<std::int32_t> row_of_slot_;
  std::vector<std::uint32_t> gen_of_slot_;
  std::vector<std::int64_t> deleted_id_, deleted_step_;
  std::vector<std::int32_t> free_slots_;
  std::vector<std::int32_t> pending_delete_;  // slots

  // ball-ball contacts: neighbour list, per-pair history and per-pair results
  CellGrid grid_;
  PairList pairs_;
  std::vector<ContactHistory> hist_;
  std::vector<std::uint8_t> touch_;
  std::vector<Vec3, NoInitAllocator<Vec3>> pf_, ptj_;  // per pair: force on i, torque on j (cross pairs only)
  std::vector<double> row_fn_;  // per ball: sum of |normal force| of its pairs as i and its walls
  std::size_t split_ = 0;       // first row of the upper half (see compute_forces)
  std::vector<std::uint32_t> row_cost_;  // prefix sums of the estimated pair work per row
  std::vector<double> pe_strain_, pe_damp_, pe_fric_;
  // ball-wall contacts, in rows by ball
  std::vector<std::int32_t> wstart_, wplane_;
  std::vector<ContactHistory> whist_;
  std::vector<std::uint8_t> wtouch_;
  std::vector<double> we_strain_, we_damp_, we_fric_, we_bound_;
  std::vector<Vec3> wf_;  // force on the ball of each wall contact
  // local damping force of the last evaluation (only when some material uses it)
  std::vector<Vec3> fdamp_, tdamp_;
  bool any_local_damping_ = false;

  std::vector<std::int64_t> old_ids_;  // ball ids by row at the last build
  // the previous build's lists, kept to carry histories over (and reuse their memory)
  PairList old_pairs_;
  std::vector<ContactHistory> old_hist_, old_whist_;
  std::vector<std::uint8_t> old_touch_, old_wtouch_;
  std::vector<std::int32_t> old_wstart_, old_wplane_;
  struct KeyedHistory {
    std::uint64_t key;
    ContactHistory h;
    ContactAux aux;
  };
  // extra per-contact history (ContactAux), only while some pair's model needs it
  bool need_aux_ = false;
  std::vector<ContactAux> aux_, old_aux_, waux_, old_waux_;
  std::vector<KeyedHistory> keyed_, keyed_wall_;
  double skin_ = -1;
  bool list_valid_ = false;
  bool forces_valid_ = false;
  bool dt_dirty_ = true;
  double dt_ = 0;
  double time_ = 0;
  std::int64_t step_ = 0;
  std::int64_t builds_ = 0;
  std::int64_t next_id_ = 1;
  std::int64_t next_wall_id_ = 1;
  double max_rel_overlap_ = 0;
  double max_disp2_ = 0;          // largest squared displacement since the last build (from the drift)
  std::size_t first_bad_ = 0;     // first row with a non-finite state, or n

  // bonds, in ascending id; loads of the last evaluation (per bond) and the break log
  std::vector<Bond> bonds_;
  struct BondLoad {
    Vec3 f, ta, tb;
    bool broke;
  };
  std::vector<BondLoad> bond_load_;
  std::vector<BondBreak> bond_breaks_;
  std::int64_t next_bond_id_ = 1;
  double bond_released_ = 0;

  std::vector<ClumpTemplate> templates_;
  std::vector<Clump> clumps_;
  // meshes, bodies, cables, measures
  std::vector<MeshWall> meshes_;
  std::vector<Body> bodies_;
  std::vector<Cable> cables_;
  std::vector<Measure> measures_;
  struct MeshCandidate {
    std::int32_t mesh, tri;
  };
  std::vector<std::int32_t> mcstart_;        // per ball row: CSR into mcand_ (empty when no meshes)
  std::vector<MeshCandidate> mcand_;
  std::vector<std::int32_t> mrows_;          // rows that have candidates
  struct MeshContact {
    std::int32_t row, slot;
    std::uint32_t gen;
    std::int32_t mesh;
    std::uint32_t feature;                   // kind << 30 | index
    Vec3 n;
    ContactHistory h;
    ContactAux aux;
  };
  std::vector<MeshContact> mesh_contacts_, old_mesh_contacts_;
  struct MeshLoad {  // what a ball-mesh contact puts on its wall, and its energy terms
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    double strain = 0, damping = 0, friction = 0, boundary = 0;
  };
  struct MeshBlock {  // the contacts of a block of rows, found in parallel, reduced in order
    std::vector<MeshContact> contacts;
    std::vector<MeshLoad> loads;
    double max_rel = 0;
  };
  std::vector<MeshBlock> mesh_blocks_;
  void mesh_row(std::size_t i, double dt_hist, bool track, MeshBlock& out);
  double mesh_strain_ = 0, cable_strain_ = 0;

  Energy acc_;  // accumulated terms
  std::mt19937_64 rng_;

  struct Callback {
    Schedule when;
    std::function<void()> fn;
    std::int64_t next_step = 0;
    double next_time = 0;
  };
  std::vector<Callback> callbacks_;
  PhaseTimes times_;
};

}  // namespace scree
