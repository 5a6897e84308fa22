#include "lua/schema.hpp"

#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

#include "engine/contact/registry.hpp"
#include "engine/state/materials.hpp"

namespace scree::lua {

namespace {
constexpr double kI = std::numeric_limits<double>::infinity();
using T = OptType;

std::string type_name(OptType t) {
  switch (t) {
    case T::number:
      return "number";
    case T::integer:
      return "integer";
    case T::string:
      return "string";
    case T::boolean:
      return "boolean";
    case T::vec3:
      return "vec3";
    case T::table:
      return "table";
    case T::function:
      return "function";
    case T::material:
      return "material or name";
    case T::number_or_auto:
      return "number or \"auto\"";
    case T::any:
      return "any";
  }
  return "?";
}

// w:contact's options: the pair, the model and every model parameter of the contact-model table
std::vector<OptSpec> contact_options() {
  static const std::string model_doc = "a registered model name (default \"" + std::string(kDefaultContactModel) + "\")";
  static std::deque<std::string> docs;  // the options' texts (a deque keeps them in place)
  std::vector<OptSpec> opts = {
      {"between", T::table, true, 0, 0, false, false, "two materials (handles or names)"},
      {"model", T::string, false, 0, 0, false, false, model_doc},
  };
  for (const ContactParam* p : contact_params()) {
    std::string doc(p->doc);
    if (p->kind == ParamKind::ratios) doc += " in " + param_range_text(*p);
    if (!p->unit.empty()) doc += ", " + std::string(p->unit);
    std::string models;
    std::size_t n = 0;
    for (const auto& m : contact_models())
      for (const auto& u : m.params)
        if (u.param == p) models += (n++ ? ", " : "") + std::string(m.name);
    doc += n == contact_models().size() ? " (any model)" : " (" + models + ")";
    docs.push_back(doc);
    if (p->kind == ParamKind::number)
      opts.push_back({p->key, T::number, false, p->lo, p->hi, p->lo_open, p->hi_open, docs.back()});
    else
      opts.push_back({p->key, p->kind == ParamKind::ratios ? T::table : T::string, false, 0, 0, false, false, docs.back()});
  }
  return opts;
}

// a doc text that ends in an engine default, "... (default 0.5)"; the rows hold views, so the
// texts are kept for the life of the program
std::string_view with_default(std::string_view doc, double value) {
  static std::deque<std::string> texts;
  std::ostringstream s;
  s << doc << " (default " << value << ")";
  return texts.emplace_back(s.str());
}

std::string range_text(const OptSpec& o) {
  if (o.type != T::number && o.type != T::integer && o.type != T::number_or_auto) return "";
  const bool has_lo = std::isfinite(o.lo), has_hi = std::isfinite(o.hi);
  std::ostringstream s;
  if (has_lo && has_hi)
    s << (o.lo_open ? "(" : "[") << o.lo << ", " << o.hi << (o.hi_open ? ")" : "]");
  else if (has_lo)
    s << (o.lo_open ? "> " : ">= ") << o.lo;
  else if (has_hi)
    s << (o.hi_open ? "< " : "<= ") << o.hi;
  return s.str();
}
}  // namespace

const std::vector<CallSpec>& calls() {
  // w:contact's model and parameters come from the contact-model table
  static const std::string contact_signature = "w:contact{ between = {a, b}, model = \"" + std::string(kDefaultContactModel) + "\", ... }";
  static const std::string contact_doc =
      "Assign a contact model and its parameters to a material pair (PFC's contact-model table). A pair with "
      "no entry uses \"" +
      std::string(kDefaultContactModel) +
      "\" with series-combined kn, ks and the smaller friction, and no dashpots. "
      "`scree help models` lists the models and their parameters.";
  static const std::vector<CallSpec> rows = {
      {"world",
       "scree.world{ ... } -> world",
       "Create a world. Gravity in m/s^2 (z is up); dt \"auto\" is safety x the critical step of the stiffest "
       "contact each ball can make (thesis eq. 2.2.1).",
       {
           {"gravity", T::vec3, false, -kI, kI, false, false, "gravitational acceleration, m/s^2 (default {0, 0, -9.81})"},
           {"dt", T::number_or_auto, false, 0, kI, true, false, "time step in s, or \"auto\" (default)"},
           {"safety", T::number, false, 0, 2, true, false, "safety factor on the critical step (default 0.8)"},
           {"seed", T::integer, false, 0, 9.007199254740992e15, false, false, "seed of the world's random generator (default 1)"},
           {"skin", T::number, false, 0, kI, false, false, "Verlet skin, m (default 0.1 x the mean ball diameter)"},
           {"max_overlap", T::number, false, 0, kI, true, false,
            "stop the run when an overlap exceeds this fraction of the smaller radius (default 0.5)"},
           {"max_move", T::number, false, 0, 1e6, true, false,
            "stop the run when a ball moves more than this fraction of its radius in one step (default 0.5: keep it at most 1 - max_overlap, "
            "or a ball may cross a wall unseen)"},
           {"energy", T::boolean, false, 0, 0, false, false, "track dissipated energy from step 0 (default false: from the first w:energy())"},
       }},
      {"material",
       "w:material{ ... } -> material",
       "Define a material. kn and ks are the material's stiffnesses; a contact uses their series combination "
       "(thesis eq. 2.3.4). Walls given no material are rigid.",
       {
           {"name", T::string, true, 0, 0, false, false, "unique name"},
           {"density", T::number, true, 0, kI, true, false, "kg/m^3"},
           {"kn", T::number, false, 0, kI, true, false, "normal stiffness, N/m (the linear model; give kn or young)"},
           {"ks", T::number, false, 0, kI, true, false, "shear stiffness, N/m (default: kn)"},
           {"friction", T::number, false, 0, kI, false, false, with_default("Coulomb friction coefficient", kDefaultFriction)},
           {"local_damping", T::number, false, 0, 1, false, true, with_default("PFC local damping alpha, thesis eq. 2.4.1", kDefaultLocalDamping)},
           {"young", T::number, false, 0, kI, true, false, "Young's modulus, Pa (Hertzian models)"},
           {"poisson", T::number, false, 0, 0.5, false, true, "Poisson's ratio (Hertzian models)"},
       }},
      {"contact", contact_signature, contact_doc, contact_options()},
      {"ball",
       "w:ball{ ... } -> ball",
       "Create one ball. Fields are properties: pos vel spin force torque radius mass id material; pos, vel, "
       "spin and radius are writable.",
       {
           {"pos", T::vec3, true, 0, 0, false, false, "centre, m (each coordinate within 1e9 m of the origin)"},
           {"radius", T::number, true, 0, kI, true, false, "m"},
           {"material", T::material, true, 0, 0, false, false, "material handle or name"},
           {"vel", T::vec3, false, 0, 0, false, false, "velocity, m/s (default 0)"},
           {"spin", T::vec3, false, 0, 0, false, false, "angular velocity, rad/s (default 0)"},
       }},
      {"generate",
       "w:generate{ ... } -> group",
       "Place balls at random without overlap, each wholly inside a box region, seeded by the world's seed. "
       "Give count or porosity. Random placement jams near porosity 0.62: make denser beds by settling.",
       {
           {"region", T::table, true, 0, 0, false, false, "{ min = vec3, max = vec3 }"},
           {"material", T::material, true, 0, 0, false, false, "material handle or name"},
           {"radius", T::any, false, 0, 0, false, false, "a radius, or a uniform range { min, max }, m (or give psd)"},
           {"psd", T::table, false, 0, 0, false, false,
            "sieve data { {size, passing}, ... }: diameters (m) increasing, cumulative fractions passing ending at 1, "
            "interpolated linearly between sizes (thesis §5.3); the group gets psd = { {size, target, produced}, ... } "
            "and psd_error (the largest deviation)"},
           {"shapes", T::table, false, 0, 0, false, false,
            "{ {template, fraction}, ... }: clumps instead of balls, templates by number fraction (summing to 1), the drawn "
            "size their bounding diameter, orientations random; needs count; the group (of member balls) gets clumps = { ... }"},
           {"basis", T::string, false, 0, 0, false, false,
            "\"number\" (default: fractions of the particle count, as the thesis used them) or \"mass\" (a sieve analysis)"},
           {"count", T::integer, false, 0, 1e9, false, false, "number of balls"},
           {"porosity", T::number, false, 0, 1, true, true, "target porosity of the region"},
           {"vel", T::vec3, false, 0, 0, false, false, "initial velocity, m/s (default 0)"},
           {"attempts", T::integer, false, 1, 1e12, false, false, "placement tries (default 200 per ball + 10000)"},
       }},
      {"plane",
       "w:plane{ ... } -> plane",
       "An infinite plane wall acting on both sides. Plane fields: point, normal, vel (writable), force, id.",
       {
           {"point", T::vec3, true, 0, 0, false, false, "a point on the plane, m"},
           {"normal", T::vec3, true, 0, 0, false, false, "normal (any length > 0)"},
           {"material", T::material, false, 0, 0, false, false, "material (default: rigid)"},
           {"vel", T::vec3, false, 0, 0, false, false, "prescribed velocity, m/s (default 0)"},
       }},
      {"mesh",
       "w:mesh{ ... } -> mesh",
       "A triangle-mesh wall from an ASCII or binary STL file or from triangles given in Lua. Corners are welded, "
       "degenerate triangles dropped (counted in mesh.dropped), non-manifold edges reported. A ball touches each "
       "connected surface patch once (face, edge or vertex), with the pair's contact model. The mesh frame is the "
       "file's; pos and orientation place it (x_world = pos + R x_mesh). Mesh fields: id, triangles, vertices, "
       "dropped, open_edges, nonmanifold_edges, closed, pos, orientation, vel, spin (pos, vel and spin writable unless "
       "the mesh belongs to a body; writing pos moves it in one jump), force, torque (on the mesh, about its pivot), lo, hi (mesh-frame bounding "
       "box).",
       {
           {"file", T::string, false, 0, 0, false, false, "STL file (relative names: next to the script first)"},
           {"triangles", T::table, false, 0, 0, false, false, "{ {a, b, c}, ... }: corners counter-clockwise seen from outside, m"},
           {"scale", T::number, false, 0, kI, true, false, "factor applied to the coordinates (default 1; 1e-3 for a file in mm)"},
           {"material", T::material, false, 0, 0, false, false, "material (default: rigid)"},
           {"pos", T::vec3, false, 0, 0, false, false, "world position of the mesh frame's origin, m (default 0)"},
           {"orientation", T::table, false, 0, 0, false, false, "unit quaternion {w, x, y, z}, mesh frame -> world (default identity)"},
           {"vel", T::vec3, false, 0, 0, false, false, "prescribed velocity, m/s (default 0)"},
           {"spin", T::vec3, false, 0, 0, false, false, "prescribed angular velocity about center, rad/s (default 0)"},
           {"center", T::vec3, false, 0, 0, false, false, "world point the spin turns about (default: bounding-box centre)"},
           {"contact", T::boolean, false, 0, 0, false, false, "false: a virtual mesh that touches nothing (a measure's volume; default true)"},
       }},
      {"body",
       "w:body{ ... } -> body",
       "A free rigid body (thesis §3.1): Newton for its centre of gravity, Euler's equations in principal axes with "
       "the quaternion update of eq. 3.1.9 for its rotation, second order as a whole. Its walls move with it and "
       "the balls' contact forces on them act on it, with gravity and cables. Its reference frame is its meshes' "
       "frame (the world frame when it has none). Body fields: pos (cg, world), vel, spin, orientation "
       "(reference -> world), force, torque (about the cg, last step, without gravity), contact_force, pitch, "
       "roll, yaw (rad; R = Rz(yaw) Ry(pitch) Rx(roll), right-handed about world y, x, z), mass, inertia (world), "
       "moments (principal), cg (reference frame), id, kinetic; pos, vel, spin, orientation are writable.",
       {
           {"walls", T::any, false, 0, 0, false, false, "a mesh or a list of meshes sharing one frame"},
           {"mass", T::number, false, 0, kI, true, false, "kg"},
           {"density", T::number, false, 0, kI, true, false, "kg/m^3: mass, cg and inertia of the solid the closed meshes bound"},
           {"cg", T::vec3, false, 0, 0, false, false, "centre of gravity in the reference frame, m (default: the meshes' centroid)"},
           {"inertia", T::table, false, 0, 0, false, false, "3x3 tensor about the cg in the reference frame, kg m^2"},
           {"vel", T::vec3, false, 0, 0, false, false, "initial velocity of the cg, m/s"},
           {"spin", T::vec3, false, 0, 0, false, false, "initial angular velocity, world frame, rad/s"},
           {"lock", T::any, false, 0, 0, false, false,
            "degrees of freedom held fixed: any of \"x\", \"y\", \"z\", \"roll\", \"pitch\", \"yaw\" (world axes); "
            "{ \"y\", \"roll\", \"yaw\" } keeps a body in the x-z plane (a symmetry plane)"},
       }},
      {"cable",
       "w:cable{ ... } -> cable",
       "A virtual drag cable (thesis §3.2): a spring from a hitch point on a body to a fixed anchor, reeled in at a "
       "constant speed. It starts taut at zero tension; its rest length shrinks by speed x dt each step and it "
       "pulls with stiffness x (length - rest) along the hitch-anchor line only while stretched. Its stiffness "
       "enters the automatic time step (body mass over total cable stiffness). Cable fields: force (on the body), "
       "tension, length, rest, taut, work (done on the body), hitch (world), anchor, speed (writable), stiffness, id.",
       {
           {"body", T::any, true, 0, 0, false, false, "the body it pulls"},
           {"hitch", T::vec3, true, 0, 0, false, false, "hitch point in the body's reference frame, m"},
           {"anchor", T::vec3, true, 0, 0, false, false, "the fixed end (the drag origin), world, m"},
           {"stiffness", T::number, true, 0, kI, true, false, "N/m"},
           {"speed", T::number, false, -kI, kI, false, false, "reel-in speed, m/s (default 0)"},
           {"damping", T::number, false, 0, kI, false, false,
            "critical-damping ratio of a dashpot beside the spring, c = 2 zeta sqrt(k m_body) (default 0: the thesis's pure spring)"},
       }},
      {"body_contact",
       "w:body_contact{ ... } -> contact",
       "Let a body's mesh vertices touch a wall: one plane, or one mesh that no body carries (a rig's rigid floor "
       "under a bucket). Balls touch every mesh; meshes touch nothing else unless a body_contact says so. Each vertex of "
       "the body's contact meshes that is behind the wall (a plane's back is the side its normal points away from; a "
       "mesh's, the side its triangles face away from) by less than reach is pushed back by a linear spring "
       "stiffness x depth and a dashpot 2 damping sqrt(stiffness m_body) on the approach speed (never pulling), with a "
       "shear spring and a dashpot of the same ratio, limited by friction x the normal force (Coulomb). n vertices touching "
       "at once act as one spring n x stiffness with damping ratio damping x sqrt(n). Only vertices are tested: an edge that crosses "
       "the wall between its ends is not seen, so give coarse plates enough vertices where they may touch. The "
       "automatic time step includes the body's mass on every vertex's spring at once. Contact fields: force, torque "
       "(on the body about its cg, last step, world), touching (vertices in contact), stiffness, friction, reach, id.",
       {
           {"body", T::any, true, 0, 0, false, false, "the body whose vertices touch"},
           {"wall", T::any, true, 0, 0, false, false, "a plane, or a mesh that no body carries"},
           {"stiffness", T::number, true, 0, kI, true, false, "normal stiffness per vertex, N/m"},
           {"shear", T::number, false, 0, kI, false, false, "shear stiffness per vertex, N/m (default: the normal stiffness)"},
           {"friction", T::number, false, 0, kI, false, false, "Coulomb coefficient (default 0)"},
           {"damping", T::number, false, 0, kI, false, false,
            "critical-damping ratio of each vertex's normal and shear dashpots, with the body's mass (default 0)"},
           {"reach", T::number, false, 0, kI, true, false,
            "how far behind the wall a vertex still touches it, m (default: 5 % of the body's largest mesh diagonal); deeper, it goes through"},
       }},
      {"measure",
       "w:measure{ mesh = m } -> measure",
       "Count the balls whose centres lie inside a closed mesh (thesis §3.3), moving with it. Reading a field "
       "evaluates it for the current step (a winding-number test behind a bounding-box filter). Measure fields: "
       "count, mass (kg), volume (of the mesh, m^3), ball_volume (of the balls inside, m^3), seconds (cost of "
       "the last evaluation).",
       {
           {"mesh", T::any, true, 0, 0, false, false, "a closed mesh (an open one is an error naming its open edges)"},
       }},
      {"clump_template",
       "w:clump_template{ name = ..., spheres = { {x, y, z, r}, ... } } -> template",
       "A rigid set of spheres in its own frame. By default its volume, centroid and inertia are those of the "
       "union (an overlap counts once): exact for disjoint spheres, otherwise by exact chords over a 512 x 512 grid "
       "of columns (the error estimate compares 256 columns; about 1e-6 for two spheres); mass = \"sum\" takes them "
       "as PFC3D 3.0 did. Template fields: name, count, mass (\"union\" or \"sum\"), volume (the volume a clump's "
       "mass is taken from: density x volume x scale^3), union_volume (the solid the spheres fill, either way), "
       "centroid, inertia (per unit density, about the centroid), error, method (\"sum\" for the sum), bound.",
       {
           {"name", T::string, true, 0, 0, false, false, "unique name"},
           {"mass", T::string, false, 0, 0, false, false,
            "\"union\" (default: the mass properties of the solid the spheres fill, an overlap counted once) or \"sum\" "
            "(PFC3D 3.0's clump: each sphere whole, summed, so an overlap counts once per sphere covering it and two "
            "spheres a radius apart weigh 18.5 % more than their union; centroid and inertia of the summed spheres)"},
           {"spheres", T::table, false, 0, 0, false, false, "{ {x, y, z, r}, ... } in the template frame, m"},
           {"fill", T::table, false, 0, 0, false, false,
            "instead of spheres: fill a closed shape, { mesh = m | file = \"rock.stl\", scale = 1, count = 20, coverage = 0.95, "
            "resolution = 24 }: the deepest uncovered point of a resolution^3 grid inside the shape becomes a sphere touching its "
            "surface, until count spheres or coverage of the grid points; the log gives the union's share of the shape's volume"},
       }},
      {"clump",
       "w:clump{ template = t, pos = ..., material = ... } -> clump",
       "A clump: a rigid body of the template's mass properties (mass = density x template volume x scale^3: the "
       "union's, or the summed spheres' for a template of mass = \"sum\"), its centroid at pos. Its "
       "members are ordinary balls of the material that collide as spheres (members of one clump never touch "
       "each other); their forces, less their own weight, reduce onto the clump, which carries the weight of "
       "the union and integrates like w:body (Euler's equations in principal axes). Local damping acts on the "
       "clump's resultant. Clump fields: pos, vel, spin, orientation, mass, inertia (world), moments, force "
       "(resultant of the last step), id, count, template; pos, vel, spin, orientation are writable.",
       {
           {"template", T::any, true, 0, 0, false, false, "a template or its name"},
           {"pos", T::vec3, true, 0, 0, false, false, "world position of the union's centroid, m"},
           {"material", T::material, true, 0, 0, false, false, "material of the members"},
           {"orientation", T::any, false, 0, 0, false, false, "unit quaternion {w, x, y, z} (template -> world) or \"random\" (seeded)"},
           {"vel", T::vec3, false, 0, 0, false, false, "initial velocity, m/s"},
           {"spin", T::vec3, false, 0, 0, false, false, "initial angular velocity, world frame, rad/s"},
           {"scale", T::number, false, 0, kI, true, false, "the template's lengths times this (default 1)"},
       }},
      {"planes",
       "w:planes() -> { plane, ... }",
       "Every plane wall in creation order (those of w:box too): the handles of a restored world's planes.",
       {}},
      {"meshes",
       "w:meshes() -> { mesh, ... }",
       "Every mesh wall in creation order (virtual ones too): the handles of a restored world's meshes.",
       {}},
      {"bodies", "w:bodies() -> { body, ... }", "Every body in creation order: the handles of a restored world's bodies.", {}},
      {"cables", "w:cables() -> { cable, ... }", "Every cable in creation order: the handles of a restored world's cables.", {}},
      {"measures", "w:measures() -> { measure, ... }", "Every measure in creation order: the handles of a restored world's measures.", {}},
      {"body_contacts",
       "w:body_contacts() -> { contact, ... }",
       "Every body-wall contact (w:body_contact) in creation order: the handles of a restored world's.",
       {}},
      {"clumps",
       "w:clumps{ ... } -> { clump, ... }",
       "The live clumps (deleted ones left out, also those w:delete took this step): all, or "
       "those passing the filters, in creation order. Copy a settled clump with w:clump{ template = c.template, "
       "pos = c.pos, orientation = c.orientation, scale = c.scale, material = c.material }.",
       {
           {"region", T::table, false, 0, 0, false, false, "{ min = vec3, max = vec3 }: centroids inside the box"},
           {"template", T::string, false, 0, 0, false, false, "clumps of this template (by name)"},
       }},
      {"rock_shapes",
       "w:rock_shapes([{ mass = \"union\" | \"sum\" }]) -> { elongated, pyramid, flat, round }",
       "Define the four crushed-rock shapes of thesis §5.1 as clump templates (named elongated, pyramid, flat and "
       "round), each with a bounding diameter of 1 m so that a size from w:generate or a clump's scale is its "
       "bounding diameter.",
       {
           {"mass", T::string, false, 0, 0, false, false,
            "the templates' mass convention as w:clump_template takes it: \"union\" (default) or \"sum\" (PFC3D 3.0, "
            "in which thesis table 5.1's density was calibrated)"},
       }},
      {"checkpoint",
       "w:checkpoint(file [, scene]) -> path",
       "Save the complete state: balls, materials and the pair table, planes, meshes, bodies, cables, measures, "
       "clumps, bonds, the neighbour list with every contact history, the energy terms and the random generator, so that "
       "scree.restore(file) continues bit for bit. Callbacks (w:every) are Lua functions and are not saved, but "
       "their schedules are: register them again on the restored world in the same order with the same "
       "intervals and each is next due when it would have been (the first registered differently starts it "
       "and the rest afresh). w:bodies(), w:cables(), w:measures() and w:body_contacts() give the handles. A "
       "relative name goes into the run's output folder. Written to file.tmp and renamed, so an existing file "
       "is replaced only by a complete one. scene = { key = string | number | boolean, ... } tags what the "
       "state holds (bed shape, size, material, seed, ...) for scree.restore to check.",
       {}},
      {"restore",
       "scree.restore(file [, scene]) -> world",
       "A world from a checkpoint (a relative name: as given, else in the output folder). A file of another "
       "checkpoint format, a truncated or damaged one is an error naming it, and nothing is overwritten. With "
       "scene, the file's scene tags must equal it: a checkpoint saved from a different scene is an error "
       "naming each key that differs (\"bed = rect in the file, parabolic here\").",
       {}},
      {"bond",
       "w:bond{ a = ball, b = ball, kind = \"parallel\"|\"contact\", kn = , ks = , strength = { normal = , shear = }, radius = } -> bond",
       "Bond two touching balls (thesis §2.5.2, PFC style). The bond starts unloaded and acts alongside the contact "
       "model. Its forces grow incrementally with the relative motion of the contact point: normal force += -K_n "
       "v_n dt, shear force += -K_s v_t dt; a parallel bond (a cement disk of radius R = radius x the smaller ball "
       "radius, A = pi R^2, I = pi R^4/4, J = pi R^4/2) has K_n = kn A, K_s = ks A and also twisting and bending "
       "moments (stiffness ks J, kn I); a contact bond has K_n = kn, K_s = ks and no moments. It breaks when the "
       "tensile stress -F_n/A + |M_b| R/I exceeds strength.normal or the shear stress |F_s|/A + |M_t| R/J exceeds "
       "strength.shear (contact bond: tensile force, shear force); the break is logged (w:bond_breaks()) and the "
       "pair is an ordinary contact again. Bond fields: id, intact, a, b, kind, kn, ks, radius (of the disk, m), "
       "normal_force (N, > 0 compression), shear_force (vec3, on a), twist (N m), bending (vec3, N m), sigma, tau "
       "(Pa; contact bond: N), strain (J).",
       {
           {"a", T::any, true, 0, 0, false, false, "a ball"},
           {"b", T::any, true, 0, 0, false, false, "another ball, touching a (within gap)"},
           {"kind", T::string, false, 0, 0, false, false, "\"parallel\" (default: a cement disk with moments) or \"contact\" (a point of glue)"},
           {"kn", T::number, true, 0, kI, true, false, "normal stiffness: parallel Pa/m (stress per metre of normal displacement), contact N/m"},
           {"ks", T::number, true, 0, kI, true, false, "shear stiffness: parallel Pa/m, contact N/m"},
           {"strength", T::table, false, 0, 0, false, false,
            "{ normal = , shear = }: tensile and shear strength; parallel: stresses in Pa, contact: forces in N (default: unbreakable)"},
           {"radius", T::number, false, 0, kI, true, false, "parallel: disk radius as a multiple of the smaller ball radius (default 1)"},
           {"gap", T::number, false, 0, kI, false, false, "the balls may be this far from touching, m (default 0)"},
       }},
      {"bond_all",
       "w:bond_all{ gap = 0, balls = group, kn = , ks = , ... } -> count",
       "Bond every pair of balls (of the group, when given) that touch within the gap and are not bonded yet, "
       "with the options of w:bond; members of one clump are skipped. Returns the number of new bonds. "
       "w.bonds counts the intact bonds, w.broken_bonds the broken ones.",
       {
           {"balls", T::table, false, 0, 0, false, false, "a group or list of balls (default: all)"},
           {"kind", T::string, false, 0, 0, false, false, "\"parallel\" (default: a cement disk with moments) or \"contact\" (a point of glue)"},
           {"kn", T::number, true, 0, kI, true, false, "normal stiffness: parallel Pa/m (stress per metre of normal displacement), contact N/m"},
           {"ks", T::number, true, 0, kI, true, false, "shear stiffness: parallel Pa/m, contact N/m"},
           {"strength", T::table, false, 0, 0, false, false,
            "{ normal = , shear = }: tensile and shear strength; parallel: stresses in Pa, contact: forces in N (default: unbreakable)"},
           {"radius", T::number, false, 0, kI, true, false, "parallel: disk radius as a multiple of the smaller ball radius (default 1)"},
           {"gap", T::number, false, 0, kI, false, false, "the balls may be this far from touching, m (default 0)"},
       }},
      {"bond_breaks",
       "w:bond_breaks() -> { { step, time, bond, a, b, cause, sigma, tau, energy }, ... }",
       "The broken bonds in the order they broke: step and time, bond id, ball ids a and b, cause (\"tension\" "
       "or \"shear\": the larger of sigma / strength.normal and tau / strength.shear), the stresses at breakage "
       "(contact bond: forces) and the strain energy released (J; counted in w:energy().damping while energy is "
       "tracked).",
       {}},
      {"box",
       "w:box{ ... } -> { planes }",
       "Six planes bounding a box (x-, x+, y-, y+, z-, z+), with any faces left open.",
       {
           {"min", T::vec3, true, 0, 0, false, false, "lower corner, m"},
           {"max", T::vec3, true, 0, 0, false, false, "upper corner, m"},
           {"material", T::material, false, 0, 0, false, false, "material (default: rigid)"},
           {"open", T::any, false, 0, 0, false, false, "a face or list of faces left open: \"top\", \"bottom\", \"x-\", \"x+\", \"y-\", \"y+\""},
       }},
      {"run",
       "w:run{ steps = N } or w:run{ time = T }",
       "Advance the world, running callbacks between steps.",
       {
           {"steps", T::integer, false, 0, 1e15, false, false, "number of steps"},
           {"time", T::number, false, 0, kI, false, false, "simulated seconds (at most 1e15 steps of the current dt)"},
       }},
      {"solve",
       "w:solve{ ratio = 1e-5 } -> steps",
       "Run until the mean unbalanced-force ratio (mean |resultant| / mean |normal contact force|) falls below ratio.",
       {
           {"ratio", T::number, true, 0, 1, true, false, "target ratio"},
           {"max_steps", T::integer, false, 1, 1e15, false, false, "give up after this many steps (default 1e7); a warning says so"},
           {"warn", T::boolean, false, 0, 0, false, false,
            "false: no warning when max_steps ends it (a script that settles in pieces warns once itself; default true)"},
       }},
      {"every",
       "w:every(N, fn) or w:every({ steps = N } | { time = T }, fn) -> nil",
       "Call fn(w) every N steps or every T seconds of simulated time, between steps. Adding or deleting "
       "objects from fn is allowed and takes effect at the next step.",
       {
           {"steps", T::integer, false, 1, 1e15, false, false, "interval in steps"},
           {"time", T::number, false, 0, kI, true, false, "interval in simulated seconds (one shorter than the time step calls fn once per step)"},
       }},
      {"series",
       "w:series(name) -> series; series:row{ col = value, ... }",
       "An HDF5 time-series table /series/<name>. The first row fixes the columns (stored in alphabetical order).",
       {}},
      {"frame",
       "w:frame() -> k",
       "Write snapshot k into the run file: the balls as /frames/<k> (pos, vel, spin, force, radius, material, id, clump), "
       "the planes and meshes (vertices at their pose) as /walls/<k>, the bodies, clumps and cables as /bodies/<k>; the "
       "XDMF sidecar beside the file (<script>.xmf) lists it for ParaView.",
       {}},
      {"snapshot",
       "w:snapshot{ file = \"fill_%04d.png\", ... } -> path",
       "Render the world to a PNG off screen (OSMesa): balls as shaded spheres, meshes flat-shaded with their feature "
       "edges, planes as patches seen from the balls' side (the near walls of a box stay open), cables as lines, a "
       "legend and a caption with the time and step. A relative file goes into the run's output folder, beside the "
       ".h5 file; one %04d in the name is replaced by a frame number counted per name pattern (0, 1, ...). Call it from w:every "
       "for a film. Returns the path written.",
       {
           {"file", T::string, true, 0, 0, false, false, "PNG file name; may hold one %d-style frame number such as %04d"},
           {"width", T::integer, false, 16, 16384, false, false, "pixels (default 1280)"},
           {"height", T::integer, false, 16, 16384, false, false, "pixels (default 720)"},
           {"camera", T::any, false, 0, 0, false, false,
            "a preset fitted to the scene: \"front\" (from +x), \"side\" (from -y, x to the right), \"top\", \"iso\" (default); "
            "or { eye =, target =, up =, fov = (degrees, default 30), view = preset }; or { follow = body, view = preset, "
            "size = half-width framed about its cg (m) }"},
           {"color", T::any, false, 0, 0, false, false,
            "\"speed\" (default), \"force\", \"z\", \"radius\", \"spin\", \"material\", { field = \"inside\", measure = q }, or a "
            "fixed colour: a name (\"grey\", \"sand\", ...), \"#rrggbb\" or {r, g, b} in [0, 1]"},
           {"colormap", T::string, false, 0, 0, false, false, "\"viridis\" (default), \"inferno\", \"coolwarm\", \"rainbow\", \"gray\""},
           {"range", T::table, false, 0, 0, false, false, "{lo, hi} of the colour map (default: the visible balls' extremes)"},
           {"legend", T::boolean, false, 0, 0, false, false, "colour bar or category list on the right (default true)"},
           {"cut", T::table, false, 0, 0, false, false,
            "{ point =, normal = }: a cutaway; balls whose centre lies on the normal's side are hidden and walls are clipped"},
           {"hide", T::any, false, 0, 0, false, false,
            "a group or list of groups not drawn: \"balls\", \"walls\", \"planes\", \"meshes\", \"bodies\", \"virtual\", \"cables\" "
            "(default { \"virtual\" }: contact = false meshes; hide = \"none\" shows them translucent)"},
           {"caption", T::any, false, 0, 0, false, false, "true (default): time and step at the bottom; a string is shown before them; false: none"},
           {"edges", T::boolean, false, 0, 0, false, false, "draw the meshes' feature edges (default true)"},
           {"background", T::any, false, 0, 0, false, false, "background colour (default white)"},
       }},
      {"plot",
       "scree.plot{ file = \"drag.png\", x = {...}, y = {...} | series = { {x =, y =, label =}, ... }, ... } -> path",
       "A line plot to PNG through gnuplot (Debian's gnuplot-nox, run as a child process; SCREE_GNUPLOT names another "
       "executable). A relative file goes into the run's output folder.",
       {
           {"file", T::string, true, 0, 0, false, false, "PNG file name"},
           {"x", T::table, false, 0, 0, false, false, "x values (default 1, 2, ...)"},
           {"y", T::table, false, 0, 0, false, false, "y values (one curve)"},
           {"label", T::string, false, 0, 0, false, false, "the curve's label (with x and y)"},
           {"series", T::table, false, 0, 0, false, false, "several curves: { {x = ..., y = ..., label = ...}, ... }"},
           {"title", T::string, false, 0, 0, false, false, "plot title"},
           {"xlabel", T::string, false, 0, 0, false, false, "x-axis label"},
           {"ylabel", T::string, false, 0, 0, false, false, "y-axis label"},
           {"width", T::integer, false, 64, 8192, false, false, "pixels (default 900)"},
           {"height", T::integer, false, 64, 8192, false, false, "pixels (default 560)"},
           {"points", T::boolean, false, 0, 0, false, false, "mark the data points too (default false)"},
           {"logy", T::boolean, false, 0, 0, false, false, "logarithmic y axis (default false)"},
       }},
      {"plot_series",
       "w:plot{ series = \"bucket\", x = \"x\", y = { \"force1\", \"force2\" }, file = ... } -> path",
       "Plot columns of one of the run's series (w:series, /series/<name> in the .h5 file) against another, through "
       "gnuplot as scree.plot does. Rows logged so far are flushed first.",
       {
           {"series", T::string, true, 0, 0, false, false, "series name"},
           {"x", T::string, true, 0, 0, false, false, "column on the x axis"},
           {"y", T::any, true, 0, 0, false, false, "a column name or a list of them (one curve each)"},
           {"file", T::string, true, 0, 0, false, false, "PNG file name"},
           {"title", T::string, false, 0, 0, false, false, "plot title (default: the series name)"},
           {"xlabel", T::string, false, 0, 0, false, false, "x-axis label (default: the x column)"},
           {"ylabel", T::string, false, 0, 0, false, false, "y-axis label (default: the y column when there is one)"},
           {"width", T::integer, false, 64, 8192, false, false, "pixels (default 900)"},
           {"height", T::integer, false, 64, 8192, false, false, "pixels (default 560)"},
           {"points", T::boolean, false, 0, 0, false, false, "mark the data points too (default false)"},
           {"logy", T::boolean, false, 0, 0, false, false, "logarithmic y axis (default false)"},
       }},
      {"energy",
       "w:energy() -> { kinetic, gravity, strain, friction, damping, boundary }",
       "Energy budget in J. friction, damping and boundary accumulate from the first call (or from step 0 with "
       "scree.world{ energy = true }); kinetic + gravity + strain + friction + damping - boundary stays constant.",
       {}},
      {"critical_dt",
       "w:critical_dt() -> dt, info",
       "Critical step without the safety factor; info = { ball = id, material, other, mode = \"normal\"|\"shear\"|\"body\"|\"wall\", stiffness, "
       "dashpot, bond, body, clump, motion } (dashpot: the factor sqrt(1 + zeta^2) - zeta by which that contact's dashpot shortens the spring's "
       "step, 1 without one; bond and body when one of them limits it; mode \"body\": a body's mass on its stiffest ball contact, "
       "\"wall\": on its w:body_contact springs; clump (its id) and motion (\"translation\" or \"rotation\") when a clump "
       "limits it: a clump's members move with it, so its mass and principal moments, not a member's own, meet the stiffest "
       "contact a member can make, with the normal force's lever arm the member centre's distance from each principal axis and "
       "the shear force's that plus the member's radius).",
       {}},
      {"delete",
       "w:delete(ball | group | clump)",
       "Remove balls, or a clump with its members, at the start of the next step. A group that holds clump members "
       "is refused before anything changes (delete their clumps).",
       {}},
      {"balls",
       "w:balls{ ... } -> group",
       "A group of balls: every ball, or those passing the filters. A group is a sequence of ball handles "
       "(#g, g[i], ipairs) with methods g:count(), g:mass() (kg, live balls), g:delete() (at the next step), "
       "g:set_material(m) (the mass follows the new density). w:generate returns the group it made, so a "
       "generation call tags its balls.",
       {
           {"region", T::table, false, 0, 0, false, false, "{ min = vec3, max = vec3 }: centres inside the box"},
           {"sphere", T::table, false, 0, 0, false, false, "{ center = vec3, radius = r }: centres inside the sphere"},
           {"material", T::material, false, 0, 0, false, false, "balls of this material"},
           {"clumped", T::boolean, false, 0, 0, false, false, "true: clump members only; false: free balls only"},
           {"template", T::string, false, 0, 0, false, false, "members of clumps of this template (by name)"},
       }},
      {"unbalanced", "w:unbalanced() -> ratio", "The mean unbalanced-force ratio of the last step.", {}},
      {"summary",
       "w:summary() -> { kinetic_translation, kinetic_rotation, com, max_z, mass, coordination }",
       "Bulk figures of the balls: kinetic energies (J), centre of mass (m), highest centre (m), total mass (kg), "
       "ball-ball contacts per ball.",
       {}},
      {"timers",
       "w:timers() -> { edits, move_walls, integrate_positions, place_members, neighbors, pair_forces, wall_forces, mesh_forces, bonds, loads, "
       "local_damping, integrate_velocities, checks, callbacks }",
       "Wall-clock seconds spent in each phase of the step so far (time-stamp counter, calibrated against the steady clock).",
       {}},
      {"memory",
       "w:memory() -> { balls, handles, grid, pairs, pairs_previous, planes, mesh_contacts, meshes, clumps, bonds, body_walls, damping, "
       "total, process, process_peak }",
       "Bytes of memory each part of the world holds now, counted as its arrays' capacities (what a rebuild keeps to reuse counts): "
       "balls (every per-ball array), handles (slots and deleted ids), grid (the cell grid), pairs (the neighbour list and each "
       "listed pair's history and scratch), pairs_previous (the last build's list and histories, kept to carry histories over), "
       "planes, mesh_contacts, meshes (triangles, their search grids and inside tests, each shared mesh once), clumps, bonds, "
       "body_walls, damping (local damping's per-ball forces); total is their sum. process and process_peak are the whole "
       "process's resident memory now and at its peak (Linux; absent elsewhere), which also hold Lua, the libraries and freed "
       "memory not yet returned.",
       {}},
      {"clock", "scree.clock() -> seconds", "Wall-clock seconds (monotonic) for timing a script.", {}},
      {"globals",
       "scree.globals([\"strict\" | \"loose\"]) -> mode",
       "Strict globals (the default of scree run): reading a global that was never set, or assigning a new one, is an error naming "
       "the line, so a typo fails loudly; declare variables with local, and make a global on purpose with rawset(_G, name, value). "
       "\"loose\" turns the check off (as --loose-globals does, and as scree repl starts), \"strict\" turns it on; returns the mode in "
       "force before the call.",
       {}},
      {"vec3",
       "scree.vec3(x, y, z) -> vec3",
       "A 3-vector: v.x, v[1], + - * /, -v, v:norm(), v:dot(u), v:cross(u), tostring(v). A table {x, y, z} works "
       "wherever a vector is taken.",
       {}},
      {"read_series",
       "scree.read_series(file, name) -> { column = { values... }, ... }, { column names }",
       "Read series /series/<name> back from a run file (another run's .h5, or this run's once flushed): each column as a "
       "list of numbers, and the column names in their stored order as a second value. Columns of unequal length (a run "
       "killed inside a flush) are cut to the shortest. A relative file is taken from the working directory; a missing "
       "series is an error naming the series the file holds.",
       {}},
      {"check_options",
       "scree.check_options(call, options) -> message or nil",
       "Check an option table against the schema of a call named as `scree help` lists it (\"ball\", \"rig.reduce\"): "
       "the message the call would raise (unknown key, type, range, missing required key), or nil. Lua modules use it to "
       "check their option tables and raise the message at their caller's line.",
       {}},
      // the scree.rig module (lua/modules/rig.lua): the test rig's data reduction, docs/rig.md
      {"rig.load_cell",
       "rig.load_cell(f, { rated = 2e-3, capacity_kg = 100, g = 9.81 }) -> force",
       "Eq. C.1.1 times g: a load cell's reading f in mV/V (a number or a list) to the force in N, F = (f x 1e-3 / rated) x "
       "capacity_kg x g. The options may be left out.",
       {
           {"rated", T::number, false, 0, kI, true, false, "the bridge's rated output at capacity, V/V (default 2e-3: 2 mV/V)"},
           {"capacity_kg", T::number, false, 0, kI, true, false, "the cell's capacity, kg (default 100)"},
           {"g", T::number, false, 0, kI, true, false, "gravitational acceleration, m/s^2 (default 9.81)"},
       }},
      {"rig.piston_speed",
       "rig.piston_speed(t, dp, c_p) -> { speeds }",
       "Eqs. B.1.1 / C.2.1: the piston speed v_t = c_p (dp_t - dp_(t-1)) / (t_t - t_(t-1)) from the LVDT's readings dp "
       "(a list, in the LVDT's unit, e.g. mV/V) at times t (s, increasing), with c_p the cylinder stroke over the LVDT's "
       "measuring range (m per unit of dp). One speed per sample, m/s; the first sample has no predecessor and takes the "
       "second's value.",
       {}},
      {"rig.pulley_length",
       "rig.pulley_length{ d12 =, pulley_width =, r1 =, r2 = } -> length",
       "Eq. B.1.4: the part of the cable in the pulley assembly that changes with the shaft distance d12, m: 2 d12 + 2 D12 "
       "+ l_t1 + l_t2 + s_t1 + s_t12 + 2 s_t2 with the terms of eq. B.1.5; alpha1 = asin((r2 - r1) / d12) (an open strand "
       "from an r1 to an r2 pulley) and alpha2 = asin(2 r1 / d12) (a crossed strand between two r1 pulleys).",
       {
           {"d12", T::number, true, 0, kI, true, false, "distance between the two shafts, m"},
           {"pulley_width", T::number, true, 0, kI, false, false, "the sideways step between neighbouring pulleys, m"},
           {"r1", T::number, true, 0, kI, false, false, "radius of the smaller pulleys, m"},
           {"r2", T::number, true, 0, kI, false, false, "radius of the larger pulley, m"},
       }},
      {"rig.cable_speed_factor",
       "rig.cable_speed_factor{ d12 =, pulley_width =, r1 =, r2 =, stroke = 0 } -> c_v, { min, max, error, length }",
       "Eq. B.1.6: c_v = v_cav / v_p, the drag cable's speed over the piston's, from eqs. B.1.3-B.1.5 (rig.pulley_length). "
       "With a stroke the mean over the shafts moving from d12 to d12 + stroke at constant piston speed, (delta L(d12 + "
       "stroke) - delta L(d12)) / stroke; without one the value at d12, d(delta L)/d(d12). The second value gives the "
       "least and greatest c_v over the stroke, the largest relative departure from the returned c_v (the error of "
       "taking it constant) and delta L at d12.",
       {
           {"d12", T::number, true, 0, kI, true, false, "distance between the two shafts at the stroke's start, m"},
           {"pulley_width", T::number, true, 0, kI, false, false, "the sideways step between neighbouring pulleys, m"},
           {"r1", T::number, true, 0, kI, false, false, "radius of the smaller pulleys, m"},
           {"r2", T::number, true, 0, kI, false, false, "radius of the larger pulley, m"},
           {"stroke", T::number, false, 0, kI, false, false, "how far the shafts move apart, m (default 0: c_v at d12)"},
       }},
      {"rig.drag_speed",
       "rig.drag_speed(V, c_v, { slope = 0.0686, intercept = 0.0115 }) -> speed",
       "Eq. B.1.2: the drag speed the servo gives for its input voltage V (a number or a list), c_v (slope V + "
       "intercept), m/s; the fit is the thesis rig's piston speed against voltage (fig. B.3).",
       {
           {"slope", T::number, false, -kI, kI, false, false, "piston speed per volt, m/s/V (default 0.0686)"},
           {"intercept", T::number, false, -kI, kI, false, false, "piston speed at 0 V, m/s (default 0.0115)"},
       }},
      {"rig.cable_sensor",
       "rig.cable_sensor(rv, { range = 2, full_scale = 10 }) -> distance",
       "Eq. C.3.1: a cable position sensor's reading rv in V (a number or a list) to its cable's length, r = (rv / "
       "full_scale) x range, m.",
       {
           {"range", T::number, false, 0, kI, true, false, "the sensor's measuring length, m (default 2)"},
           {"full_scale", T::number, false, 0, kI, true, false, "its output at that length, V (default 10)"},
       }},
      {"rig.trilaterate",
       "rig.trilaterate(p1, p2, p3, r1, r2, r3 [, side]) -> vec3",
       "Section C.3, eqs. C.3.2-C.3.12: the point at distances r1, r2, r3 (m, > 0) from the sensors p1, p2, p3 (vec3 or "
       "{x, y, z}): the circle where spheres 1 and 2 meet, then its two points at r3 from p3, one each side of the "
       "sensors' plane. side = 1 (default) takes the one on the side (p2 - p1) x (p3 - p1) points to, -1 the other. "
       "Sensors in a line, and distances that cannot meet, are errors naming the gap in m.",
       {}},
      {"rig.orientation",
       "rig.orientation({ pitch =, yaw =, roll = }, { pitch =, yaw =, roll = }) -> { pitch, yaw, roll }",
       "Eq. C.4.1: the inclinometer's angles (degrees, numbers or lists) less its offsets read with the bucket aligned "
       "with the rig's frame (section B.1.1; a missing offset is 0).",
       {}},
      {"rig.sync",
       "rig.sync({ t =, x = }, { t =, x = }, { quiet = 0.5, k = 8 }) -> lag, { a, b }",
       "Section C.4: the lag between two loggers from the start spike both record when the bucket starts to move: in "
       "each signal the first sample after the quiet lead-in that departs from the lead-in's mean by more than k times "
       "its standard deviation. lag = t_b - t_a at those samples, s (b's clock reads lag more than a's); the second "
       "value gives their indices.",
       {
           {"quiet", T::number, false, 0, kI, true, false, "length of the quiet lead-in at the start of each record, s (default 0.5)"},
           {"k", T::number, false, 0, kI, true, false, "the spike's threshold in standard deviations of the lead-in (default 8)"},
       }},
      {"rig.rotation",
       "rig.rotation(pitch, yaw, roll) -> {{...}, {...}, {...}}",
       "R = Rz(yaw) Ry(pitch) Rx(roll) (degrees; rows of the 3x3 matrix), the bucket frame to the rig's: the transpose of "
       "eq. C.5.2's matrix with the sin(pitch) factors its printed form drops restored; the body convention of w:body.",
       {}},
      {"rig.cg",
       "rig.cg(anchor, pitch, yaw, roll, p_ac) -> vec3",
       "Eq. C.5.1: the bucket's cg, anchor + R p_ac, with R of rig.rotation (angles in degrees as the inclinometer logs "
       "them, less their offsets) and p_ac the vector from the arch anchor to the cg in the bucket's frame (m).",
       {}},
      {"rig.read",
       "rig.read(file) -> log",
       "One logger's CSV file: a header of column names, then a row of numbers per sample (blank lines and lines starting "
       "with # skipped). A spider log has t, f1, f2 (mV/V), dp (the LVDT), rv1, rv2, rv3 (V); an inclinometer log t, "
       "pitch, yaw, roll (degrees); t in s, increasing. Returns the columns as lists (log.f1[i]), log.kind (\"spider\", "
       "\"inclinometer\" or \"both\"), log.n (rows), log.columns and log.file. A missing column is an error naming it "
       "and the columns the file has.",
       {}},
      {"rig.reduce",
       "rig.reduce{ spider =, inclinometer =, sensors =, p_ac =, c_p =, ... } -> series, info",
       "The whole chain of appendix C: sync the loggers on the start spike, then per spider sample the forces (C.1.1), "
       "the drag speed c_v x v_p (B.1.1, B.1.6), the anchor (C.3), the orientation at that instant (C.4.1, interpolated "
       "in the inclinometer's record) and the cg (C.5.1). Returns a table of columns: t (s from the spike), x, y, z (cg, "
       "m), pitch, yaw, roll (deg), force1, force2, drag (N), speed (m/s), work (J, the integral of drag x speed), ax, ay, "
       "az (the anchor, m): the dragline's /series/bucket columns and more. info = { lag, c_v, spike, start, rows }.",
       {
           {"spider", T::any, true, 0, 0, false, false, "the spider's log: a CSV file name or a table from rig.read"},
           {"inclinometer", T::any, false, 0, 0, false, false, "the inclinometer's log, likewise (default: the spider's, when it has every column)"},
           {"dir", T::string, false, 0, 0, false, false, "folder of relative file names (default: the working directory)"},
           {"sensors", T::table, true, 0, 0, false, false, "{ p1, p2, p3 }: the cable sensors' positions in the rig's frame, m"},
           {"side", T::integer, false, -1, 1, false, false, "rig.trilaterate's side (default 1)"},
           {"p_ac", T::vec3, true, 0, 0, false, false, "arch anchor to cg in the bucket's frame, m"},
           {"c_p", T::number, true, 0, kI, true, false, "cylinder stroke over the LVDT's range, m per unit of dp"},
           {"c_v", T::number, false, 0, kI, true, false, "cable speed over piston speed (or give pulleys)"},
           {"pulleys", T::table, false, 0, 0, false, false, "rig.cable_speed_factor's options, for c_v"},
           {"load_cell", T::table, false, 0, 0, false, false, "rig.load_cell's options"},
           {"cable_sensor", T::table, false, 0, 0, false, false, "rig.cable_sensor's options"},
           {"offsets", T::table, false, 0, 0, false, false, "{ pitch =, yaw =, roll = }: the inclinometer's offsets, degrees (default 0)"},
           {"lag", T::number, false, -kI, kI, false, false, "the inclinometer's clock less the spider's, s (default: from the start spike)"},
           {"sync", T::table, false, 0, 0, false, false,
            "{ spider = \"f1\", inclinometer = \"pitch\", quiet = 0.5, k = 8 }: the columns and rig.sync's options for the spike"},
           {"skip", T::integer, false, 0, 1e9, false, false, "samples left out after the spike (default 1: the spike's own)"},
           {"log", T::any, false, 0, 0, false, false, "a series (w:series) that receives each row as well"},
       }},
  };
  return rows;
}

const CallSpec* find_call(std::string_view name) {
  for (const CallSpec& c : calls())
    if (c.name == name) return &c;
  return nullptr;
}

namespace {
std::string models_text(bool md) {
  std::ostringstream s;
  for (const auto& m : contact_models()) {
    std::string reads;
    for (const auto& r : m.reads) reads += (reads.empty() ? "" : ", ") + std::string(r.name);
    s << (md ? "### model `" : "model ") << m.name << (md ? "`\n\n" : "\n  ") << m.doc << "\n\n";
    if (md) s << "Reads the materials' " << reads << ".\n\n| parameter | unit | range | when omitted | meaning |\n|---|---|---|---|---|\n";
    for (const auto& p : m.params) {
      const ContactParam& c = *p.param;
      if (md)
        s << "| `" << c.key << "` | " << c.unit << " | " << param_range_text(c) << " | " << p.deflt << " | " << p.doc << " |\n";
      else
        s << "  " << c.key << (c.unit.empty() ? "" : " [" + std::string(c.unit) + "]") << " " << param_range_text(c) << ": " << p.doc
          << " (default: " << p.deflt << ")\n";
    }
    if (!md) s << "  reads the materials' " << reads << "\n";
    s << "\n";
  }
  return s.str();
}

// the module a call belongs to ("rig" for "rig.cg"), or "" for the scree table and the world
std::string_view module_of(const CallSpec& c) {
  const auto dot = c.name.find('.');
  return dot == std::string_view::npos ? std::string_view() : c.name.substr(0, dot);
}

// what the reference says before a module's calls (scree.rig is the only module so far)
std::string module_text(bool md) {
  if (md)
    return "`local rig = require(\"scree.rig\")` in any script: the test rig's data reduction of thesis appendices B and C, "
           "shipped inside the scree binary (lua/modules/rig.lua). [rig.md](rig.md) has the equations and their use on a rig's "
           "logs. Bad input is an error at the caller's line naming the function and the value.";
  return " (local rig = require(\"scree.rig\"); docs/rig.md)";
}
}  // namespace

std::string help_text(std::string_view topic) {
  std::ostringstream s;
  if (topic.empty()) {
    s << "Scree " << SCREE_VERSION << " - DEM workbench scripted from Lua\n\n"
      << "usage: scree run script.lua [--threads N] [--out DIR] [--set name=value ...] [--quiet]\n"
      << "       scree render run.h5 --frame K [--out file.png] [--camera iso] [--color speed] [--size WxH]\n"
      << "       scree help [topic]\n\ncalls (scree help <name> for options):\n";
    std::string_view module;
    for (const CallSpec& c : calls()) {
      if (module_of(c) != module && !module_of(c).empty()) s << "\nmodule scree." << module_of(c) << module_text(false) << ":\n";
      module = module_of(c);
      s << "  " << c.signature << "\n";
    }
    s << "\nother topics: models (contact models and their parameters)\n";
    return s.str();
  }
  if (topic == "models") return models_text(false);
  const CallSpec* c = find_call(topic);
  if (!c) {
    s << "no help on '" << topic << "'. Topics: models";
    for (const CallSpec& k : calls()) s << ", " << k.name;
    s << "\n";
    return s.str();
  }
  s << c->signature << "\n\n" << c->doc << "\n";
  if (!c->opts.empty()) s << "\noptions:\n";
  for (const OptSpec& o : c->opts) {
    s << "  " << o.key << " (" << type_name(o.type) << (o.required ? ", required" : "") << ")";
    const std::string r = range_text(o);
    if (!r.empty()) s << " " << r;
    s << ": " << o.doc << "\n";
  }
  return s.str();
}

std::string reference_markdown() {
  std::ostringstream s;
  s << "# Lua API reference\n\n"
    << "Generated by `scree help --markdown` from the schema that validates every option table "
       "(lua/schema.cpp); a test keeps this file equal to that output. Units are SI, z is up. Every number must be finite: "
       "math.huge and NaN are refused whatever the range.\n\n";
  std::string_view module;
  for (const CallSpec& c : calls()) {
    if (module_of(c) != module && !module_of(c).empty()) s << "## Module `scree." << module_of(c) << "`\n\n" << module_text(true) << "\n\n";
    module = module_of(c);
    s << (module.empty() ? "## `" : "### `") << c.signature << "`\n\n" << c.doc << "\n\n";
    if (!c.opts.empty()) {
      s << "| option | type | required | range | meaning |\n|---|---|---|---|---|\n";
      for (const OptSpec& o : c.opts)
        s << "| `" << o.key << "` | " << type_name(o.type) << " | " << (o.required ? "yes" : "") << " | " << range_text(o) << " | " << o.doc
          << " |\n";
      s << "\n";
    }
  }
  s << "## Contact models\n\n" << models_text(true);
  return s.str();
}

}  // namespace scree::lua
