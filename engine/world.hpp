#pragma once
// The World facade: the C++ API that lua/ and the tests use. It owns the state and runs the
// step as a list of named, timed phases (DESIGN §4, docs/architecture.md).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/collision/pair_contacts.hpp"
#include "engine/contact/bond_store.hpp"
#include "engine/contact/frame.hpp"
#include "engine/core/energy.hpp"
#include "engine/core/scheduler.hpp"
#include "engine/core/timer.hpp"
#include "engine/core/types.hpp"
#include "engine/dynamics/bodies.hpp"
#include "engine/dynamics/clump_store.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/state/ball_store.hpp"
#include "engine/state/materials.hpp"
#include "engine/walls/body_walls.hpp"
#include "engine/walls/mesh_contacts.hpp"
#include "engine/walls/plane_contacts.hpp"

namespace scree {

/// The default of WorldOptions::max_move. The run stops when an overlap exceeds max_overlap of
/// the smaller radius, i.e. when a ball's centre comes within (1 - max_overlap) r of a wall (0.5 r
/// with the default): a band 2 (1 - max_overlap) r wide about the wall. A ball can cross a wall,
/// or another ball, without that check ever seeing it only by stepping over the whole band in one
/// step; a ball and a wall that each move less than (1 - max_overlap) r per step cannot. Half a
/// radius is that bound for the default max_overlap; it is also where a linear contact of the
/// critical step at safety 0.8 overlaps by 0.62 r at its peak, already past the overlap limit.
inline constexpr float kDefaultMaxMove = 0.5f;

/// Options of scree.world{...}.
struct WorldOptions {
  Vec3 gravity{0, 0, -9.81};
  double dt = 0;                ///< fixed step when !dt_auto, s
  double safety = 0.8;          ///< safety factor on the critical step
  std::uint64_t seed = 1;       ///< seed of the world's random generator
  double skin = -1;             ///< Verlet skin, m; < 0: 0.1 x the mean ball diameter at the first build
  double max_overlap = 0.5;     ///< stop when an overlap exceeds this fraction of the smaller radius
  bool dt_auto = true;          ///< dt = safety * critical step
  bool energy = false;          ///< track the dissipated-energy terms from step 0
  std::uint8_t unused[2] = {};  ///< explicit padding: checkpoints and the state hash read every byte
  /// Stop when a ball would move more than this fraction of its radius in one step
  /// (kDefaultMaxMove, which says why). A float in what was padding, so that checkpoints keep
  /// their layout: a file written before it holds 0 here, read as the default.
  float max_move = kDefaultMaxMove;
};
static_assert(sizeof(WorldOptions) == 72, "WorldOptions is saved byte for byte: its size is part of the checkpoint format");

/// A fixed time step above this multiple of the critical step is refused: velocity Verlet
/// integrates a spring of angular frequency w = sqrt(k/m) stably only while w dt < 2, and the
/// critical step is sqrt(m/k) (with the dashpot's and the stiffening's reductions).
inline constexpr double kStableStepMultiple = 2.0;

/// How far from the origin a ball's centre may be on any axis, m. Beyond it the rounding of a
/// position (1e-7 m at 1e9 m) spoils contacts between millimetre balls, and squares overflow
/// long before a coordinate does; a ball placed there is refused, one that gets there stops the run.
inline constexpr double kMaxCoordinate = 1e9;

/// Throws scree::Error ("`what` (x, y, z) is beyond ...") unless every coordinate of `p` is within
/// kMaxCoordinate of the origin.
void check_position(const std::string& what, const Vec3& p);
/// Throws scree::Error naming the radius, the density and the material unless a ball of
/// `radius` made of `m` has a finite mass and moment of inertia above 0.
void check_ball_mass(const std::string& what, double radius, const Material& m);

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
  Vec3 pos = Vec3::Zero();              ///< world position of the mesh frame's origin, m
  Quat orientation = Quat::Identity();  ///< mesh frame -> world
  Vec3 vel = Vec3::Zero();              ///< prescribed velocity, m/s
  Vec3 spin = Vec3::Zero();             ///< prescribed angular velocity, rad/s (world)
  std::optional<Vec3> center;           ///< world point the spin turns about (default: bounding-box centre)
  bool contact = true;                  ///< false: a virtual mesh (no contacts), e.g. a measure's volume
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

/// Arguments of w:clump{...}.
struct ClumpSpec {
  std::int32_t tmpl = -1;               ///< template index
  Vec3 pos = Vec3::Zero();              ///< world position of the union's centroid, m
  Quat orientation = Quat::Identity();  ///< template frame -> world
  std::int32_t material = -1;
  Vec3 vel = Vec3::Zero();
  Vec3 spin = Vec3::Zero();  ///< world frame, rad/s
  double scale = 1;          ///< the template's lengths times this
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

/// What limits the automatic time step.
struct CriticalStep {
  double dt = kInf;             ///< critical step without the safety factor, s
  std::int64_t ball_id = -1;    ///< the limiting ball
  std::int32_t material = -1;   ///< its material
  std::int32_t other = -1;      ///< the material of the stiffest contact it can make
  bool rotational = false;      ///< limited by the rotational (shear) mode
  double stiffness = 0;         ///< that contact's stiffness, N/m
  std::int32_t body = -1;       ///< limited by the cables of this body instead (or its contacts: body_contact)
  bool body_contact = false;    ///< limited by the body's own mass against its stiffest ball contact
  bool wall_contact = false;    ///< limited by the body's own mass against its declared wall contacts (w:body_contact)
  std::int64_t bond = -1;       ///< limited by this bond (its stiffness added to the pair's contact)
  std::int64_t clump = -1;      ///< limited by this clump (id): its mass or principal moment on a member's contact
  bool clump_rotation = false;  ///< the clump's rotation (else its translation); `rotational` then names the shear spring
  /// what that contact's dashpot (and a stiffer unloading) takes off the spring's step,
  /// sqrt(1 + zeta^2) - zeta over the stiffening (1: neither)
  double dashpot = 1;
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
  Handle handle_of_slot(std::int32_t slot) const { return balls_.handle_of_slot(slot); }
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
  std::vector<Plane>& planes() { return pw_.planes; }
  const std::vector<Plane>& planes() const { return pw_.planes; }

  // clumps
  std::size_t add_clump_template(const ClumpTemplate& t);
  std::size_t add_clump(const ClumpSpec& spec);
  const std::vector<ClumpTemplate>& clump_templates() const { return cl_.templates; }
  std::vector<Clump>& clumps() { return cl_.clumps; }
  const std::vector<Clump>& clumps() const { return cl_.clumps; }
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
  const std::vector<Bond>& bonds() const { return bd_.bonds; }
  /// An intact bond by id, or nullptr when it broke or was removed with a ball.
  const Bond* find_bond(std::int64_t id) const;
  const std::vector<BondBreak>& bond_breaks() const { return bd_.breaks; }
  /// Strain energy released by broken bonds since energy tracking started, J (in Energy::damping).
  double bond_energy_released() const { return bd_.released; }

  // meshes, bodies, cables, measures
  std::size_t add_mesh(const MeshSpec& spec);
  std::size_t add_body(const BodySpec& spec);
  std::size_t add_cable(const CableSpec& spec);
  std::size_t add_measure(std::int32_t mesh);
  std::vector<MeshWall>& meshes() { return bo_.meshes; }
  const std::vector<MeshWall>& meshes() const { return bo_.meshes; }
  std::vector<Body>& bodies() { return bo_.bodies; }
  const std::vector<Body>& bodies() const { return bo_.bodies; }
  std::vector<Cable>& cables() { return bo_.cables; }
  const std::vector<Cable>& cables() const { return bo_.cables; }
  /// A measure, evaluated now if the state moved on since its last evaluation.
  const Measure& measure(std::size_t k);
  std::size_t measure_count() const { return bo_.measures.size(); }
  /// Call after writing a body's state directly.
  void touch_bodies() {
    forces_valid_ = false;
    list_valid_ = false;
    sync_meshes();
  }
  /// Let a body's mesh vertices touch a plane or a mesh that no body carries (body_walls.hpp);
  /// returns its index. Throws scree::Error naming the argument that is out of range.
  std::size_t add_body_wall(const BodyWallSpec& spec);
  const std::vector<BodyWall>& body_walls() const { return bw_.walls; }
  /// Vertices touching a wall (all declared body-wall contacts), last step.
  const std::vector<BodyWallContact>& body_wall_contacts() const { return bw_.contacts; }
  /// Number of touching ball-mesh contacts.
  std::size_t mesh_contact_count() const { return mc_.contacts.size(); }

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
  /// Progress output: called with (0, -1) when a run starts, then with the steps it has taken and
  /// its planned total about once a second of wall time, and once at its end (done >= total).
  std::function<void(std::int64_t done, std::int64_t total)> progress;
  /// Called between steps (every few steps) while running; may throw LimitReached to stop the
  /// run (the host's wall-time and memory limits, signals).
  std::function<void()> poll;
  /// The most balls this world may hold; add_ball beyond it throws LimitReached.
  void set_ball_limit(std::size_t n) { ball_limit_ = n; }
  std::size_t ball_limit() const { return ball_limit_; }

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
  std::size_t pair_count() const { return pc_.list.size(); }
  std::int64_t neighbor_builds() const { return builds_; }
  const PhaseTimes& phase_times() const { return times_; }
  /// One system's heap bytes (w:memory()).
  struct MemoryPart {
    const char* name;
    std::size_t bytes;
  };
  /// The heap bytes each system holds now (buffers' capacities, so what a rebuild keeps for
  /// reuse counts): balls, handles, grid, pairs, pairs_previous, planes, mesh_contacts, meshes,
  /// clumps, bonds, body_walls, damping.
  std::vector<MemoryPart> memory() const;
  double skin() const { return skin_; }
  std::mt19937_64& rng() { return rng_; }
  std::int64_t next_id() { return balls_.take_id(); }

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
  // the phases of a step, in order (docs/architecture.md, "One time step")
  void apply_edits();
  void refresh_forces();
  void move_walls(double dt);
  void integrate_positions(double dt);
  void place_members(double dt);
  void update_neighbors(bool force);
  void pair_forces(double dt_history);
  void wall_forces(double dt_history);
  void mesh_forces(double dt_history);
  void bond_forces(double dt_history);
  /// dt_kick > 0 (a step): the clumps' second half too, fused with their loads.
  void body_and_clump_loads(double dt_history, double dt_kick);
  void local_damping(double dt_history);
  void integrate_velocities(double dt);
  void check_state();
  void recompute_dt();
  /// The one run loop behind run_steps, run_time and solve.
  struct Until {
    std::int64_t steps = -1;  ///< >= 0: this many steps
    double time = -1;         ///< >= 0: until the simulated time reaches this
    double ratio = 0;         ///< > 0: until the unbalanced-force ratio falls below it (checked every 10 steps)
    std::int64_t max_steps = 0;
  };
  std::int64_t advance(const Until& until);
  // meshes, bodies and cables (world_bodies.cpp)
  void sync_meshes();
  void build_mesh_candidates();
  void mesh_row(std::size_t i, double dt_hist, bool track, MeshBlock& out);
  void body_loads(double dt_history);
  // body-wall contacts (world_body_walls.cpp)
  void body_wall_forces(double dt_history);
  double mesh_displacement() const;
  // bonds (world_bonds.cpp)
  void remove_dead_bonds();
  void bond_critical_step(CriticalStep& best, const std::vector<double>& kn_max, const std::vector<double>& ks_max, const std::vector<double>& damp_n,
                          const std::vector<double>& damp_s) const;
  double bond_strain() const;
  // clumps (world_clumps.cpp)
  void place_members(Clump& c, bool positions);
  const ClumpMembers& clump_members();
  double place_members(std::size_t j, const ClumpMembers& m, const Mat3& r, bool positions);
  void clump_loads(double dt_history, double dt_kick);
  // checkpoints (world_checkpoint.cpp): the concatenation of every system's own save
  void save_state(std::vector<unsigned char>& out) const;
  void load_state(const std::vector<unsigned char>& in, const std::string& what);
  /// The cross-references of a loaded state, range-checked (throws scree::Error naming the field).
  void check_loaded(const io::LoadCheck& check) const;

  WorldOptions opt_;
  MaterialTable mats_;
  // the systems, each owning its data and its save/load
  BallStore balls_;      // ball rows and handles
  PairContacts pc_;      // neighbour list and ball-ball contacts
  PlaneContacts pw_;     // planes and ball-plane contacts
  MeshContacts mc_;      // ball-mesh contacts
  BondStore bd_;         // bonds
  ClumpStore cl_;        // clump templates and clumps
  BodyStore bo_;         // meshes, bodies, cables, measures
  BodyWallStore bw_;     // bodies' vertices against declared walls
  EnergyLedger ledger_;  // accumulated energy terms
  Scheduler sched_;      // w:every callbacks (their schedules are saved, not the functions)
  // local damping force of the last evaluation (only when some material uses it)
  std::vector<Vec3> fdamp_, tdamp_;
  bool any_local_damping_ = false;

  // the step's own state
  bool need_aux_ = false;  // some pair's model keeps extra per-contact history
  double skin_ = -1;
  bool list_valid_ = false;
  bool forces_valid_ = false;
  bool dt_dirty_ = true;
  double dt_ = 0;
  double time_ = 0;
  std::int64_t step_ = 0;
  std::size_t ball_limit_ = static_cast<std::size_t>(-1);
  std::int64_t builds_ = 0;
  std::int64_t next_wall_id_ = 1;
  double max_rel_overlap_ = 0;
  double max_disp2_ = 0;       // largest squared displacement since the last build (from the drift)
  std::size_t first_bad_ = 0;  // first row with a non-finite state, or n
  std::mt19937_64 rng_;
  PhaseTimes times_;
};

}  // namespace scree
