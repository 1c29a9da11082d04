#pragma once
// Walls in the engine: the scene's wall set, each particle's wall contacts (closest points on the
// polygons within re, found by the geometry index), the penetration guard, and the wall models
// that turn contacts into virtual wall points for the operators.
//
// A wall model contributes to the operators only through VirtualPoints: a virtual point k of
// particle i sits at r_i + offset_k, carries the pressure P_k = P_source + pressure_offset_k and
// the velocity u_k. G-StoP sources its points from i itself (eq. 33: P_k - P_i is the hydrostatic
// Neumann value, known); a mirror model such as ERP sources them from fluid particles j. The
// operators and the PPE never ask which model is active (STYLE.md, point 3).
#include "core/parallel.hpp"
#include "engine/model.hpp"
#include "engine/motion.hpp"
#include "engine/neighbours.hpp"
#include "geometry/wall_index.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace slosh::engine {

// A particle touches at most this many distinct walls (three planes meet at a box corner; one more
// for a corner next to a baffle). Further contacts are dropped, nearest kept.
constexpr int kMaxContacts = 4;

template <int D>
struct WallContact {
  Vec<D> normal;    // unit vector from the particle to its closest point on the wall
  double distance;  // m, distance to that point
  int wall;         // index into the WallSet
  int primitive;    // the wall's triangle or segment that holds the point
};

// A probe's own face and a crossed face are one surface when their normals are within 30 degrees
// (the feature-edge angle of render/: the facets of a smooth CAD surface meet at less, a box's
// faces at 90).
constexpr double kOwnFaceCos = 0.8660254037844386;  // cos 30 degrees
// A segment whose crossing lies within this fraction of the own-wall tolerance of its end merely
// ends on the face (a probe on the surface, or in a corner where two faces meet): round-off, not
// a wall between.
constexpr double kProbeTouchFraction = 1e-6;

template <int D>
class WallSet {
 public:
  void add(std::string name, std::unique_ptr<geometry::WallIndex> index, bool is_closed);
  std::size_t size() const { return walls_.size(); }
  const std::string& name(std::size_t w) const { return walls_[w].name; }
  // The wall's geometry in its body frame (its pose at rest, as the scene gives it).
  const geometry::WallIndex& index(std::size_t w) const { return *walls_[w].index; }
  bool is_closed(std::size_t w) const { return walls_[w].is_closed; }

  // Prescribed motion (engine/motion.hpp). Walls without one stay at rest and cost nothing extra.
  void set_motion(std::size_t w, std::unique_ptr<Motion> motion);
  bool any_moving() const { return moving_; }
  // Moves every wall with a motion to its pose at time t (s); the pose before is kept for the
  // crossing test of the step that ends at t, and the wall travel bound grows by the largest
  // displacement of any point of any moving wall.
  void set_time(double t);
  const RigidState& state(std::size_t w) const { return walls_[w].state; }
  // m: the farthest any point of a moving wall's body box travels from its pose at t0 to its pose
  // at t1 (the straight distance; the wall's state is not changed).
  double largest_move(double t0, double t1) const;
  // m: an upper bound of how far any wall point has moved since t = 0 (summed per step).
  double travel() const { return travel_; }

  // Queries in world coordinates, answered in the body frame (the BVH is never rebuilt).
  int query_within(std::size_t w, const Eigen::Vector3d& p, double radius, std::span<geometry::WallCandidate> out,
                   const geometry::KnownWall* skip = nullptr) const;
  geometry::WallCandidate closest_on(std::size_t w, int primitive, const Eigen::Vector3d& p) const;
  // A world point in wall w's body frame at the current pose (the point itself for a wall at rest).
  Eigen::Vector3d to_body(std::size_t w, const Eigen::Vector3d& p) const;
  // The crossing of a particle's move from `from` (at the previous pose) to `to` (at the current pose).
  bool first_crossing(std::size_t w, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double& t, Eigen::Vector3d& normal) const;
  // True when the segment from -> to (world points, both at the current pose) crosses a wall face
  // that is not `to`'s own: what a probe on a wall's surface uses to leave out fluid that lies
  // behind a wall or round a convex edge (engine/probes.hpp). Its own face: one parallel to
  // own_normal (the world unit normal of its nearest face within near_to, nearest_face;
  // null when there is none) whose plane lies within near_to (m) of `to`. A segment that merely
  // ends on a face is not blocked by it.
  bool blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double near_to, const Eigen::Vector3d* own_normal) const;
  // The face nearest p within radius (m), over every wall: its closest point and its world unit
  // normal, oriented towards p (for p on the face, the normal of the face's stored winding); none
  // when no wall comes that near.
  std::optional<geometry::WallCandidate> nearest_face(const Eigen::Vector3d& p, double radius) const;
  // Rigid-wall kinematics at the current time at a world point x (m/s, m/s^2).
  Vec<D> velocity(std::size_t w, const Vec<D>& x) const;
  Vec<D> acceleration(std::size_t w, const Vec<D>& x) const;
  // World bounds of every wall at the current pose.
  geometry::Aabb bounds() const;
  // True when p lies inside the first closed wall (the tank) and inside no later closed wall (a
  // solid body standing in the tank: an obstacle, a column), or when no wall is closed. The
  // scene's order says which is the tank (README.md, [[walls]]).
  bool is_inside_tank(const Vec<D>& p) const;

 private:
  struct Wall {
    std::string name;
    std::unique_ptr<geometry::WallIndex> index;
    bool is_closed;
    std::unique_ptr<Motion> motion;  // null: at rest
    RigidState state, previous;
  };
  std::vector<Wall> walls_;
  bool moving_ = false;
  double travel_ = 0.0;
};

// The wall contacts of every particle, and what tells when they must be queried again.
// The contacts themselves sit in a pool that only particles with contacts hold an entry of (in the
// 3D tank at l0 = 0.01 m about 30 % of them): 4 slots of 40 bytes for every particle were 160
// bytes a particle at the run's peak (docs/validation.md, "Peak memory").
template <int D>
struct WallContacts {
  using Slots = std::array<WallContact<D>, kMaxContacts>;
  std::vector<int> slot;            // each particle's pool entry, -1 for none; held exactly when count > 0
  std::vector<Slots> pool;
  std::vector<int> free_slots;      // pool entries no particle holds
  std::vector<std::uint8_t> count;  // contacts of each particle (0 = far from every wall)
  std::vector<double> clearance;    // m, distance to the nearest wall seen at anchor (a lower bound there)
  std::vector<Vec<D>> anchor;       // m, where the last query was made
  std::vector<double> travel_at_anchor;  // m, the walls' travel bound when the last query was made
  // For reuse (model.wall_reuse_distance): the anchor in the body frame of contact 0's wall, and
  // the distance at the anchor of the nearest candidate that would have made a new contact had it
  // been within re (m; the query radius when there was none).
  std::vector<Vec<D>> anchor_body;
  std::vector<double> reach;
  std::vector<std::uint8_t> stale;  // scratch: 1 where a particle was moved after its query
  // Scratch of update_contacts, one list per thread: particles that found contacts without holding
  // an entry (with what they found), and particles whose entry is free again.
  struct Arrival {
    std::uint32_t particle;
    Slots contacts;
  };
  std::vector<std::vector<Arrival>> arrivals;
  std::vector<std::vector<std::uint32_t>> departures;
  void resize(std::size_t n);
  void invalidate();  // forces a query for every particle

  // The contacts of i, of which the first count[i] are set.
  const Slots& of(std::size_t i) const { return slot[i] >= 0 ? pool[static_cast<std::size_t>(slot[i])] : none_; }
  // The pool entry of i, given one if it has none (serial code only: the pool may grow).
  Slots& hold(std::size_t i);
  // Room in the pool for `entries` more held entries without a reallocation (serial).
  void make_room(std::size_t entries);
  // Hands the entries of update_contacts' departures and arrivals over (serial).
  void settle();
  // After the particles were permuted (particle i is the old particle order[i]): entries follow their
  // particles and the pool is laid out anew in particle order, without free entries, so that a pass
  // over the particles reads it in order. done: one byte per entry of scratch.
  template <class Index>
  void permute(const std::vector<Index>& order, std::vector<std::uint8_t>& done);

 private:
  void compact(std::vector<std::uint8_t>& done);
  static inline const Slots none_{};
  std::vector<int> order_;  // scratch of compact
  std::vector<std::uint32_t> handover_;    // scratch of settle: departures, in particle order
  std::vector<const Arrival*> arriving_;  // scratch of settle: arrivals, in particle order
};

template <int D>
template <class Index>
void WallContacts<D>::permute(const std::vector<Index>& order, std::vector<std::uint8_t>& done) {
  permute_in_place(slot, order, done);
  compact(done);
}

struct WallQueryStats {
  std::size_t queries = 0;  // particles whose lower bound required a query
  std::size_t skipped = 0;  // particles proven out of reach without a query
  std::size_t reused = 0;   // particles near a wall that kept their primitives (no query)
};

// Contacts at positions: every wall closer than re, one contact per distinct wall plane. A particle
// whose clearance lower bound (clearance - |r - anchor|) exceeds re is skipped without a query.
// Reuse (model.wall_reuse_distance > 0): a particle whose contacts all lie on one wall and which
// has moved less than that distance relative to the wall since its last query keeps its contacts'
// primitives, and each contact is recomputed exactly on its primitive; a query is made when a new
// wall could have come within re or a kept contact has left it. The cost: a neighbouring facet of a curved mesh that became
// nearer than the kept one is not seen until the next query (measured in docs/validation.md,
// "Wall-query reuse").
// only: when given, particles with only[i] == 0 keep their contacts (they have not moved).
template <int D>
WallQueryStats update_contacts(const WallSet<D>& walls, const Model<D>& model, const std::vector<Vec<D>>& positions,
                               WallContacts<D>& contacts, const std::vector<std::uint8_t>* only = nullptr);

// True when a wall separates particles a and b: b lies behind one of a's contact planes or a
// behind one of b's. The neighbour list leaves such pairs out (build_neighbour_list's keep, which
// is symmetric so the list stays so): with a thin baffle, the fluid on its two sides stops seeing
// through it. Without walls in reach (closed tanks, fluid on one side only) nothing is left out.
template <int D>
bool separated_by_wall(const std::vector<Vec<D>>& positions, const WallContacts<D>& contacts, std::size_t a,
                       std::size_t b) {
  auto behind = [&](std::size_t from, std::size_t other) {
    for (int c = 0; c < contacts.count[from]; ++c) {
      const WallContact<D>& ct = contacts.of(from)[static_cast<std::size_t>(c)];
      if ((positions[other] - positions[from]).dot(ct.normal) > ct.distance) return true;
    }
    return false;
  };
  return behind(a, b) || behind(b, a);
}

struct GuardStats {
  std::size_t crossings_stopped = 0;  // moves that would have crossed a wall
  std::size_t pushed_out = 0;         // particles moved back to the guard distance
  std::size_t reverted = 0;           // moves undone entirely (a corrected move crossed again)
};

// Penetration guard, part 1: a move old -> new that crosses a wall is stopped at the guard
// distance on the particle's side, and the velocity component into the wall is removed.
// contacts must describe the old positions (their clearance bounds which particles can cross).
template <int D>
GuardStats stop_crossings(const WallSet<D>& walls, const Model<D>& model, const WallContacts<D>& contacts,
                          const std::vector<Vec<D>>& old_positions, std::vector<Vec<D>>& positions,
                          std::vector<Vec<D>>& velocities);

// Penetration guard, part 2: with contacts at the new positions, a particle closer to a wall than
// the guard distance is moved out to it (never across another wall) and stops approaching it.
template <int D>
GuardStats keep_clearance(const WallSet<D>& walls, const Model<D>& model, const std::vector<Vec<D>>& old_positions,
                          std::vector<Vec<D>>& positions, std::vector<Vec<D>>& velocities, WallContacts<D>& contacts);

template <int D>
struct VirtualPoints {
  std::vector<int> offsets;  // N + 1: points of i occupy [offsets[i], offsets[i] + count[i])
  std::vector<int> count;
  std::vector<Vec<D>> offset;          // m, r_k - r_i
  std::vector<double> weight;          // w(|r_k - r_i|), times G-StoP's support fade (walls.cpp, kMirrorFadeLow)
  std::vector<int> source;             // -1: the pressure comes from i itself; else from fluid particle j
  std::vector<double> pressure_offset;  // Pa, P_k = P_source + pressure_offset
  std::vector<Vec<D>> velocity;        // m/s, u_k
  std::vector<std::int8_t> contact;    // which of i's contacts made the point
  int begin(std::size_t i) const { return offsets[i]; }
  int end(std::size_t i) const { return offsets[i] + count[i]; }
  // Reserves bound(i) slots for particle i (a wall model's upper bound) and sizes every field;
  // the model then fills [offsets[i], offsets[i] + count[i]). listed, when given, gets the
  // particles with at least one slot, in order (taken in the same serial pass as the offsets).
  template <class Bound>
  void layout(std::size_t n, Bound&& bound, std::vector<int>* listed = nullptr) {
    offsets.resize(n + 1);
    count.resize(n);
    // The bounds in parallel (G-StoP's walks its stamp's lattice indices: serial, it was a tenth
    // of the glass's wall terms), their running sum serially.
    parallel_for(n, [&](std::size_t i) { count[i] = bound(i); });
    offsets[0] = 0;
    if (listed) listed->clear();
    for (std::size_t i = 0; i < n; ++i) {
      offsets[i + 1] = offsets[i] + count[i];
      if (listed && count[i] > 0) listed->push_back(static_cast<int>(i));
    }
    const std::size_t capacity = static_cast<std::size_t>(offsets[n]);
    for (auto* v : {&offset, &velocity}) v->resize(capacity);
    weight.resize(capacity);
    source.resize(capacity);
    pressure_offset.resize(capacity);
    contact.resize(capacity);
  }
};

// The interface of a wall model. One virtual call per stage per step; the particle loop lives
// inside the implementation.
template <int D>
class WallModel {
 public:
  virtual ~WallModel() = default;
  virtual const char* name() const = 0;
  // Upper bound of the virtual points that one contact produces.
  virtual int points_per_contact(const Model<D>& model) const = 0;
  // Places the virtual points of every particle at positions, with their pressure offsets and
  // their no-slip velocities from the fluid velocities (eq. 34-36). One pass: G-StoP's mirror
  // support (which fades a point in) and its Shepard velocity are the same kernel sum.
  virtual void build(const Model<D>& model, const WallSet<D>& walls, const std::vector<Vec<D>>& positions,
                     const std::vector<Vec<D>>& velocities, const NeighbourList& list, const WallContacts<D>& contacts,
                     VirtualPoints<D>& out) const = 0;
};

// The registry of wall models by name ("gstop", "erp"). Throws InputError listing the known names.
template <int D>
std::unique_ptr<WallModel<D>> make_wall_model(const std::string& name);
std::vector<std::string> wall_model_names();

// Eq. 27: the reflection R = I - 2 n (x) n through a plane of unit normal n (ERP's mirror).
template <int D>
Mat<D> reflection_matrix(const Vec<D>& n);

// Orthonormal stamp frame: column 0 is n (unit), the others span the wall plane. Built with
// Rodrigues' rotation of e_x onto n (eq. 31 as NOTES.md corrects it), so R e_x = n and R R^T = I.
template <int D>
Mat<D> stamp_frame(const Vec<D>& n);

}  // namespace slosh::engine
