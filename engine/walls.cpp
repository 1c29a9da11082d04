#include "engine/walls.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "engine/kernel_sums.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

namespace slosh::engine {
namespace {

// Two contacts belong to the same wall plane when their face normals (oriented towards the
// particle) differ by less than this angle: a curved wall faceted into small triangles stays one
// wall, while the two faces of a corner down to a 15-degree wedge stay two.
const double kSameWallCos = std::cos(25.0 * M_PI / 180.0);
// A candidate whose closest point lies on or behind an accepted wall's plane (within this
// fraction of l0, round-off only) is a neighbouring facet of that wall, not a wall of its own.
constexpr double kPlaneToleranceRatio = 1e-9;
// Candidates kept per wall and per query; more than enough for meshes a few times finer than l0.
constexpr int kCandidatesPerWall = 48;
// A virtual point stands for fluid mirrored through the wall, so it counts only as far as its mirror
// image lies in fluid. The support s of a mirror point is the kernel sum over i and its neighbours
// there, as a fraction of its value at a site of a full lattice (1 + n0). On a lattice s is about
// 0.77 or more inside the fluid and on the free-surface row (truncation of the neighbour list
// included), and about 0.23 one layer above the free surface. Without the rule the stamp of a
// particle where a wall meets the free surface reaches above the water line, and the pressures
// extrapolated there drive a slow instability from the tank's top corners.
// The point's weight is faded in over s in [kMirrorFadeLow, kMirrorFadeHigh] (a smoothstep), not
// switched at one threshold: a switch made the stamp's weight jump whenever a mirror's support
// crossed it, which it does as particles near the water line drift by round-off, and every jump
// was a one-step pulse of the number density. In the 90-degree tank at rest (l0 = 0.01 m) those
// pulses gave the floor force dipoles of 3-6 % of the water's weight every 10-16 steps after 3 s
// (144 steps of [3, 5] s beyond 60 N/m; 1 with the fade). The band lies between the two lattice
// values: a point inside the fluid (s >= 0.77) keeps its full weight, one a layer above the water
// line (s = 0.23) keeps 1.6 % of it.
constexpr double kMirrorFadeLow = 0.2;
constexpr double kMirrorFadeHigh = 0.6;
// Two contacts meet in an acute corner when the fluid's wedge between them is narrower than 80
// degrees: their normals then differ by more than 100 degrees. A right-angled corner (a box
// tank's, faceting noise included) keeps the mirror test; the 45- and 30-degree corners of the
// paper's tanks and the 15-degree wedge skip it.
const double kAcuteCornerCos = std::cos(100.0 * M_PI / 180.0);
// Below this fraction of a lattice site's kernel sum a mirror's Shepard average of the fluid
// velocity is not formed (it would divide by nearly nothing).
constexpr double kMirrorSupportFloor = 1e-6;

// The weight factor of a G-StoP point whose mirror has support s (see kMirrorFadeLow): 0 up to
// kMirrorFadeLow, 1 from kMirrorFadeHigh, C1-continuous between.
double mirror_fade(double s) { return smoothstep((s - kMirrorFadeLow) / (kMirrorFadeHigh - kMirrorFadeLow)); }

struct TaggedCandidate {
  geometry::WallCandidate c;
  int wall;
};

}  // namespace

template <int D>
void WallSet<D>::add(std::string name, std::unique_ptr<geometry::WallIndex> index, bool is_closed) {
  walls_.push_back(Wall{std::move(name), std::move(index), is_closed, nullptr, {}, {}});
}

namespace {
// The farthest a point of a body box moves between two rigid poses (m). A body point's
// displacement is affine in the point, so its largest norm over the box is reached at a corner.
double largest_corner_move(const geometry::Aabb& box, const RigidState& from, const RigidState& to) {
  double largest = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d x = box.corner(c);
    largest = std::max(largest, (to.to_world(x) - from.to_world(x)).norm());
  }
  return largest;
}
}  // namespace

template <int D>
void WallSet<D>::set_motion(std::size_t w, std::unique_ptr<Motion> motion) {
  walls_[w].motion = std::move(motion);
  moving_ = moving_ || walls_[w].motion != nullptr;
  if (walls_[w].motion) walls_[w].state = walls_[w].previous = walls_[w].motion->state(0.0);
}

template <int D>
void WallSet<D>::set_time(double t) {
  for (Wall& w : walls_) {
    if (!w.motion) continue;
    w.previous = w.state;
    w.state = w.motion->state(t);
    travel_ += largest_corner_move(w.index->bounds(), w.previous, w.state);
  }
}

template <int D>
double WallSet<D>::largest_move(double t0, double t1) const {
  double largest = 0.0;
  for (const Wall& w : walls_) {
    if (!w.motion) continue;
    largest = std::max(largest, largest_corner_move(w.index->bounds(), w.motion->state(t0), w.motion->state(t1)));
  }
  return largest;
}

template <int D>
int WallSet<D>::query_within(std::size_t w, const Eigen::Vector3d& p, double radius, std::span<geometry::WallCandidate> out,
                             const geometry::KnownWall* skip) const {
  const Wall& wall = walls_[w];
  if (!wall.motion) return wall.index->query_within(p, radius, out, skip);
  geometry::KnownWall body_skip;
  if (skip) {
    body_skip = *skip;
    body_skip.unit = wall.state.R.transpose() * skip->unit;
    body_skip.face_normal = wall.state.R.transpose() * skip->face_normal;
  }
  const int found = wall.index->query_within(wall.state.to_body(p), radius, out, skip ? &body_skip : nullptr);
  for (int k = 0; k < found; ++k) {
    out[k].point = wall.state.to_world(out[k].point);
    out[k].face_normal = wall.state.R * out[k].face_normal;
    if constexpr (D == 2) out[k].point.z() = 0.0, out[k].face_normal.z() = 0.0;
  }
  return found;
}

template <int D>
geometry::WallCandidate WallSet<D>::closest_on(std::size_t w, int primitive, const Eigen::Vector3d& p) const {
  const Wall& wall = walls_[w];
  if (!wall.motion) return wall.index->closest_on(primitive, p);
  geometry::WallCandidate c = wall.index->closest_on(primitive, wall.state.to_body(p));
  c.point = wall.state.to_world(c.point);
  c.face_normal = wall.state.R * c.face_normal;
  if constexpr (D == 2) c.point.z() = 0.0, c.face_normal.z() = 0.0;
  return c;
}

template <int D>
Eigen::Vector3d WallSet<D>::to_body(std::size_t w, const Eigen::Vector3d& p) const {
  const Wall& wall = walls_[w];
  return wall.motion ? wall.state.to_body(p) : p;
}

template <int D>
bool WallSet<D>::first_crossing(std::size_t w, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double& t, Eigen::Vector3d& normal) const {
  const Wall& wall = walls_[w];
  if (!wall.motion) return wall.index->first_crossing(from, to, t, normal);
  if (!wall.index->first_crossing(wall.previous.to_body(from), wall.state.to_body(to), t, normal)) return false;
  normal = wall.state.R * normal;
  if constexpr (D == 2) normal.z() = 0.0;
  return true;
}

template <int D>
bool WallSet<D>::blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double near_to, const Eigen::Vector3d* own_normal) const {
  // The first crossing from `from` is the farthest from `to` along the segment. It is the probe's
  // own wall when it is the face the probe sits on, or sits just inside: a face parallel to the
  // probe's nearest face (within kOwnFaceCos) whose plane lies within near_to of the probe. Told
  // by the plane, not by the distance along the segment, which for a particle at a grazing angle
  // is many times the depth; told by the nearest face, so that a side face within near_to of a
  // probe near a convex edge is not taken for its own (the fluid round the edge stays out).
  for (const Wall& wall : walls_) {
    const Eigen::Vector3d a = wall.motion ? wall.state.to_body(from) : from;
    const Eigen::Vector3d b = wall.motion ? wall.state.to_body(to) : to;
    double t;
    Eigen::Vector3d normal;
    if (!wall.index->first_crossing(a, b, t, normal)) continue;
    const Eigen::Vector3d crossing = a + t * (b - a);
    // A segment that ends on a face (a probe on the surface, or in a corner of two) touches it.
    if ((b - crossing).norm() <= kProbeTouchFraction * near_to) continue;
    const double length = normal.norm();
    if (!own_normal || !(length > 0.0)) return true;
    const Eigen::Vector3d n = (wall.motion ? Eigen::Vector3d(wall.state.R * normal) : normal) / length;
    if (std::abs(n.dot(*own_normal)) < kOwnFaceCos) return true;
    if (std::abs((b - crossing).dot(normal)) > near_to * length) return true;
  }
  return false;
}

template <int D>
std::optional<geometry::WallCandidate> WallSet<D>::nearest_face(const Eigen::Vector3d& p, double radius) const {
  std::optional<geometry::WallCandidate> nearest;
  std::array<geometry::WallCandidate, 1> found;
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (query_within(w, p, radius, found) > 0 && (!nearest || found[0].distance < nearest->distance) && found[0].face_normal.norm() > 0.0) {
      nearest = found[0];
      nearest->face_normal.normalize();
    }
  return nearest;
}

template <int D>
Vec<D> WallSet<D>::velocity(std::size_t w, const Vec<D>& x) const {
  const Wall& wall = walls_[w];
  return wall.motion ? from3<D>(wall.state.velocity(to3<D>(x))) : Vec<D>::Zero();
}

template <int D>
Vec<D> WallSet<D>::acceleration(std::size_t w, const Vec<D>& x) const {
  const Wall& wall = walls_[w];
  return wall.motion ? from3<D>(wall.state.acceleration(to3<D>(x))) : Vec<D>::Zero();
}

template <int D>
geometry::Aabb WallSet<D>::bounds() const {
  geometry::Aabb box;
  for (const Wall& w : walls_) {
    const geometry::Aabb b = w.index->bounds();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d x = b.corner(c);
      box.extend(w.motion ? w.state.to_world(x) : x);
    }
  }
  return box;
}

template <int D>
bool WallSet<D>::is_inside_tank(const Vec<D>& p) const {
  bool any_closed = false;
  for (const Wall& w : walls_) {
    if (!w.is_closed) continue;
    const Eigen::Vector3d q = w.motion ? w.state.to_body(to3<D>(p)) : to3<D>(p);
    const bool inside = w.index->contains(q);
    if (!any_closed && !inside) return false;  // outside the tank
    if (any_closed && inside) return false;    // inside a solid body within it
    any_closed = true;
  }
  return true;
}

template <int D>
void WallContacts<D>::resize(std::size_t n) {
  for (std::size_t i = n; i < slot.size(); ++i)
    if (slot[i] >= 0) free_slots.push_back(slot[i]);
  slot.resize(n, -1);
  count.resize(n, 0);
  clearance.resize(n, 0.0);
  anchor.resize(n, Vec<D>::Zero());
  travel_at_anchor.resize(n, 0.0);
  anchor_body.resize(n, Vec<D>::Zero());
  reach.resize(n, 0.0);
}

template <int D>
typename WallContacts<D>::Slots& WallContacts<D>::hold(std::size_t i) {
  if (slot[i] < 0) {
    if (!free_slots.empty()) {
      slot[i] = free_slots.back();
      free_slots.pop_back();
    } else {
      make_room(1);
      slot[i] = static_cast<int>(pool.size());
      pool.emplace_back();
    }
  }
  return pool[static_cast<std::size_t>(slot[i])];
}

// Grown with headroom, not doubled: the pool is the largest wall array, and a reallocation holds
// both blocks at once.
template <int D>
void WallContacts<D>::make_room(std::size_t entries) {
  const std::size_t from_free = std::min(entries, free_slots.size());
  const std::size_t needed = pool.size() + (entries - from_free);
  if (needed > pool.capacity()) pool.reserve(with_headroom(needed));
}

// Departures first, so that arrivals can take their entries; both in particle order, so that the
// pool's layout does not depend on which thread ran which particle. A list that once held far more
// (the first query, which sees every particle) gives its room back.
template <int D>
void WallContacts<D>::settle() {
  handover_.clear();
  for (const auto& list : departures) handover_.insert(handover_.end(), list.begin(), list.end());
  std::sort(handover_.begin(), handover_.end());
  for (std::uint32_t i : handover_) {
    free_slots.push_back(slot[i]);
    slot[i] = -1;
  }
  arriving_.clear();
  for (const auto& list : arrivals)
    for (const Arrival& a : list) arriving_.push_back(&a);
  if (!arriving_.empty()) {
    std::sort(arriving_.begin(), arriving_.end(), [](const Arrival* a, const Arrival* b) { return a->particle < b->particle; });
    make_room(arriving_.size());
    for (const Arrival* a : arriving_) hold(a->particle) = a->contacts;
  }
  constexpr std::size_t kKeptArrivals = 1024;  // room kept per thread: the arrivals of a busy step
  for (auto& list : arrivals)
    if (list.capacity() > kKeptArrivals) std::vector<Arrival>().swap(list);
  arriving_.clear();  // its pointers led into the lists just cleared or freed
  if (arriving_.capacity() > kKeptArrivals) std::vector<const Arrival*>().swap(arriving_);
}

template <int D>
void WallContacts<D>::compact(std::vector<std::uint8_t>& done) {
  // Every held entry is some particle's (settle ran after the last update): count may not
  // have been permuted yet, so it is not read here.
  order_.clear();
  for (std::size_t i = 0; i < slot.size(); ++i)
    if (slot[i] >= 0) {
      order_.push_back(slot[i]);
      slot[i] = static_cast<int>(order_.size() - 1);
    }
  const std::size_t held = order_.size();
  order_.insert(order_.end(), free_slots.begin(), free_slots.end());  // completes the permutation
  permute_in_place(pool, order_, done);
  pool.resize(held);
  free_slots.clear();
  // A pool that once held far more (the first query, which sees every particle) gives the room back.
  if (pool.capacity() > 2 * with_headroom(held)) {
    std::vector<Slots> smaller;
    smaller.reserve(with_headroom(held));
    smaller.assign(pool.begin(), pool.end());
    pool.swap(smaller);
  }
}

template <int D>
void WallContacts<D>::invalidate() {
  std::fill(clearance.begin(), clearance.end(), 0.0);
  std::fill(reach.begin(), reach.end(), 0.0);  // no reuse either: reach - moved > re fails
}

namespace {

// The unit vector from p to a candidate's closest point; on the wall itself (within tol) the face
// normal pointing away from the fluid.
template <int D>
Vec<D> towards(const geometry::WallCandidate& c, const Vec<D>& p, double tol) {
  return c.distance > tol ? Vec<D>((from3<D>(c.point) - p) / c.distance) : Vec<D>(-from3<D>(c.face_normal));
}

// Contacts from candidates sorted nearest first: one per distinct wall plane within re. Returns the
// number accepted; reach gets the distance of the nearest candidate that would have been a new
// contact within re (it bounds how far the particle may move before the set can change).
template <int D>
int accept_contacts(const TaggedCandidate* all, int total, const Vec<D>& p, double re, double tol,
                    std::array<WallContact<D>, kMaxContacts>& out, double& reach) {
  int accepted = 0;
  Vec<D> accepted_face[kMaxContacts];
  for (int k = 0; k < total; ++k) {
    const auto& c = all[k].c;
    const Vec<D> face = from3<D>(c.face_normal);
    const Vec<D> unit = towards<D>(c, p, tol);
    bool is_new_wall = true;
    for (int a = 0; a < accepted && is_new_wall; ++a) {
      if (face.dot(accepted_face[a]) > kSameWallCos) is_new_wall = false;
      else if (c.distance * unit.dot(out[a].normal) - out[a].distance > -tol) is_new_wall = false;
    }
    if (!is_new_wall) continue;
    if (c.distance >= re || accepted == kMaxContacts) {
      reach = std::min(reach, c.distance);
      break;
    }
    out[accepted] = WallContact<D>{unit, c.distance, all[k].wall, c.primitive};
    accepted_face[accepted] = face;
    ++accepted;
  }
  return accepted;
}

}  // namespace

template <int D>
WallQueryStats update_contacts(const WallSet<D>& walls, const Model<D>& model, const std::vector<Vec<D>>& positions,
                               WallContacts<D>& contacts, const std::vector<std::uint8_t>* only) {
  const std::size_t n = positions.size();
  const double re = model.re;
  const double query_radius = model.list_radius;  // larger than re, so a bound lasts several steps
  const double tol = kPlaneToleranceRatio * model.l0;
  const double travel = walls.travel();
  const double reuse = model.options.wall_reuse_distance * model.l0;
  const bool single_wall = walls.size() == 1;
  // A particle whose contacts all lie on one wall, which has moved less than reuse relative to that
  // wall since its query, and which no new wall plane can have reached, recomputes its contacts on
  // their primitives. Returns false where a query is needed.
  auto reuse_contacts = [&](std::size_t i, const Vec<D>& p) {
    const int count = contacts.count[i];
    auto& cs = contacts.pool[static_cast<std::size_t>(contacts.slot[i])];
    const int w = cs[0].wall;
    for (int c = 1; c < count; ++c)
      if (cs[c].wall != w) return false;
    const double moved = (from3<D>(walls.to_body(static_cast<std::size_t>(w), to3<D>(p))) - contacts.anchor_body[i]).norm();
    if (moved >= reuse) return false;
    // Other walls (and other planes of this one) are bounded as in the far-particle test.
    const double moved_any = single_wall ? moved : std::max(moved, (p - contacts.anchor[i]).norm() + (travel - contacts.travel_at_anchor[i]));
    if (contacts.reach[i] - moved_any <= re) return false;
    // A contact that left re would be lost while the particle could come back: query instead.
    WallContact<D> fresh[kMaxContacts];
    for (int c = 0; c < count; ++c) {
      const geometry::WallCandidate q = walls.closest_on(static_cast<std::size_t>(w), cs[c].primitive, to3<D>(p));
      if (q.distance >= re) return false;
      fresh[c] = WallContact<D>{towards<D>(q, p, tol), q.distance, w, cs[c].primitive};
    }
    // Nearest first, as a query orders them (G-StoP's covered test relies on it).
    for (int c = 1; c < count; ++c)
      for (int e = c; e > 0 && fresh[e].distance < fresh[e - 1].distance; --e) std::swap(fresh[e], fresh[e - 1]);
    for (int c = 0; c < count; ++c) cs[c] = fresh[c];
    return true;
  };
  // A lower bound of i's distance to every wall (its clearance at the anchor, less the moves since).
  auto bound_of = [&](std::size_t i) {
    return contacts.clearance[i] - (positions[i] - contacts.anchor[i]).norm() - (travel - contacts.travel_at_anchor[i]);
  };
  // Pool entries change hands after the parallel pass: a particle without one that found contacts
  // leaves them in its thread's list of arrivals, one whose contacts are gone goes on the list of
  // departures. Both are short after the first query (a pre-pass taking entries for every particle
  // within reach cost two more parallel passes a call, 1 % of the 2D tank's step).
  const std::size_t threads = static_cast<std::size_t>(std::max(1, thread_count()));
  contacts.arrivals.resize(threads);
  contacts.departures.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) contacts.arrivals[t].clear(), contacts.departures[t].clear();
  auto depart = [&](std::size_t i) {
    if (contacts.slot[i] >= 0) contacts.departures[static_cast<std::size_t>(thread_index())].push_back(static_cast<std::uint32_t>(i));
  };
  using Counts = std::pair<std::size_t, std::size_t>;  // (queried, reused)
  const Counts done = parallel_reduce(n, Counts{0, 0}, [&](std::size_t i) -> Counts {
    if (only && !(*only)[i]) return {0, 0};
    const Vec<D>& p = positions[i];
    const double bound = bound_of(i);
    if (bound > re) {
      contacts.count[i] = 0;
      depart(i);
      return {0, 0};
    }
    if (reuse > 0.0 && contacts.count[i] > 0 && reuse_contacts(i, p)) return {0, 1};
    // The nearest primitive of all walls first (a query that shrinks to it), then the candidates
    // of every wall that accept_contacts would not reject as part of that nearest wall's plane:
    // on a finely meshed curved wall its neighbouring facets are passed over without their
    // closest points, and contacts come out as from every candidate within the radius.
    TaggedCandidate all[1 + kMaxContacts * kCandidatesPerWall];
    geometry::WallCandidate buffer[kCandidatesPerWall];
    int total = 0;
    double reach = query_radius;
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (walls.query_within(w, to3<D>(p), total > 0 ? all[0].c.distance : query_radius, std::span(buffer, 1)) == 0) continue;
      if (total == 0 || buffer[0].distance < all[0].c.distance) all[0] = {buffer[0], static_cast<int>(w)};
      total = 1;
    }
    // Nearest beyond re: no contact, and accept_contacts stops at that nearest candidate, which
    // sets the reach, so the other candidates would change nothing. Most queries are of this kind:
    // particles a little beyond re of a wall, whose bound falls below re at once and which hold no
    // contacts to reuse (on the glass about 80 % of the queries). Each collected the facets within
    // the query radius in vain (the glass's wall queries 11-16 % faster without).
    if (total > 0 && all[0].c.distance < re) {
      const geometry::WallCandidate& c0 = all[0].c;
      const geometry::KnownWall known{to3<D>(towards<D>(c0, p, tol)), c0.distance, c0.face_normal, kSameWallCos, tol};
      for (std::size_t w = 0; w < walls.size(); ++w) {
        const int found = walls.query_within(w, to3<D>(p), query_radius, buffer, &known);
        // A full buffer says nothing of the candidates beyond its farthest.
        if (found == kCandidatesPerWall) reach = std::min(reach, buffer[found - 1].distance);
        for (int k = 0; k < found; ++k) {
          if (total == 1 + kMaxContacts * kCandidatesPerWall) {  // no room: nothing is known beyond
            reach = std::min(reach, buffer[k].distance);
            break;
          }
          all[total++] = {buffer[k], static_cast<int>(w)};
        }
      }
    }
    if (total > 1) std::sort(all + 1, all + total, [](const TaggedCandidate& a, const TaggedCandidate& b) { return a.c.distance < b.c.distance; });
    contacts.clearance[i] = total > 0 ? all[0].c.distance : query_radius;
    contacts.anchor[i] = p;
    contacts.travel_at_anchor[i] = travel;
    typename WallContacts<D>::Arrival arrival{};  // zeroed: the slots past the count are copied too
    const bool held = contacts.slot[i] >= 0;
    auto& cs = held ? contacts.pool[static_cast<std::size_t>(contacts.slot[i])] : arrival.contacts;
    const int accepted = accept_contacts<D>(all, total, p, re, tol, cs, reach);
    contacts.count[i] = static_cast<std::uint8_t>(accepted);
    contacts.reach[i] = reach;
    if (accepted > 0)
      contacts.anchor_body[i] = from3<D>(walls.to_body(static_cast<std::size_t>(cs[0].wall), to3<D>(p)));
    if (accepted > 0 && !held) {
      arrival.particle = static_cast<std::uint32_t>(i);
      contacts.arrivals[static_cast<std::size_t>(thread_index())].push_back(arrival);
    } else if (accepted == 0) {
      depart(i);
    }
    return {1, 0};
  }, [](Counts a, Counts b) { return Counts{a.first + b.first, a.second + b.second}; });
  contacts.settle();
  return WallQueryStats{done.first, n - done.first - done.second, done.second};
}

namespace {

template <int D>
bool first_crossing_any(const WallSet<D>& walls, const Vec<D>& from, const Vec<D>& to, double& t, Vec<D>& normal, int* which = nullptr) {
  bool found = false;
  t = 2.0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    double tw;
    Eigen::Vector3d nw;
    if (walls.first_crossing(w, to3<D>(from), to3<D>(to), tw, nw) && tw < t) {
      t = tw;
      normal = from3<D>(nw);
      found = true;
      if (which) *which = static_cast<int>(w);
    }
  }
  return found;
}

}  // namespace

template <int D>
GuardStats stop_crossings(const WallSet<D>& walls, const Model<D>& model, const WallContacts<D>& contacts,
                          const std::vector<Vec<D>>& old_positions, std::vector<Vec<D>>& positions,
                          std::vector<Vec<D>>& velocities) {
  const double guard = model.options.wall_guard_distance * model.l0;
  const double travel = walls.travel();
  std::atomic<std::size_t> stopped{0}, reverted{0};
  parallel_for(positions.size(), [&](std::size_t i) {
    const Vec<D> disp = positions[i] - old_positions[i];
    const double reach = disp.norm();
    const double bound = contacts.clearance[i] - (old_positions[i] - contacts.anchor[i]).norm() - (travel - contacts.travel_at_anchor[i]);
    if (bound > reach + guard) return;  // cannot reach any wall in this move
    double t;
    Vec<D> nf;
    int wall = 0;
    if (!first_crossing_any(walls, old_positions[i], positions[i], t, nf, &wall)) return;
    stopped.fetch_add(1, std::memory_order_relaxed);
    positions[i] = old_positions[i] + t * disp + guard * nf;  // nf points back to the particle's side
    const double vn = (velocities[i] - walls.velocity(static_cast<std::size_t>(wall), positions[i])).dot(nf);  // relative to the wall
    if (vn < 0.0) velocities[i] -= vn * nf;
    double t2;
    Vec<D> n2;
    if (first_crossing_any(walls, old_positions[i], positions[i], t2, n2)) {
      positions[i] = old_positions[i];
      velocities[i] = walls.velocity(static_cast<std::size_t>(wall), old_positions[i]);  // held where it was, moving with the wall
      reverted.fetch_add(1, std::memory_order_relaxed);
    }
  });
  return GuardStats{stopped.load(), 0, reverted.load()};
}

template <int D>
GuardStats keep_clearance(const WallSet<D>& walls, const Model<D>& model, const std::vector<Vec<D>>& old_positions,
                          std::vector<Vec<D>>& positions, std::vector<Vec<D>>& velocities, WallContacts<D>& contacts) {
  const double guard = model.options.wall_guard_distance * model.l0;
  std::atomic<std::size_t> pushed{0}, reverted{0};
  contacts.stale.resize(positions.size());
  parallel_for(positions.size(), [&](std::size_t i) {
    bool moved = false;
    contacts.stale[i] = 0;
    Vec<D> target = positions[i];
    for (int c = 0; c < contacts.count[i]; ++c) {
      const WallContact<D>& ct = contacts.of(i)[c];
      if (ct.distance >= guard) continue;
      target -= (guard - ct.distance) * ct.normal;
      const Vec<D> u_wall = walls.velocity(static_cast<std::size_t>(ct.wall), positions[i] + ct.distance * ct.normal);
      const double vn = (velocities[i] - u_wall).dot(ct.normal);  // > 0: approaching this wall
      if (vn > 0.0) velocities[i] -= vn * ct.normal;
      moved = true;
    }
    if (!moved) return;
    pushed.fetch_add(1, std::memory_order_relaxed);
    double t;
    Vec<D> nf;
    if (first_crossing_any(walls, old_positions[i], target, t, nf)) {
      target = old_positions[i];
      velocities[i].setZero();
      reverted.fetch_add(1, std::memory_order_relaxed);
    }
    positions[i] = target;
    contacts.clearance[i] = 0.0;  // contacts are stale: query again
    contacts.stale[i] = 1;
  });
  // Only the pushed particles moved: the others' contacts are exact as they are.
  if (pushed.load() > 0) update_contacts(walls, model, positions, contacts, &contacts.stale);
  return GuardStats{0, pushed.load(), reverted.load()};
}

template <int D>
Mat<D> stamp_frame(const Vec<D>& n) {
  Mat<D> R;
  if constexpr (D == 2) {
    R << n.x(), -n.y(), n.y(), n.x();
  } else {
    const Vec<3> ex = Vec<3>::UnitX();
    const Vec<3> axis = ex.cross(n);
    const double s = axis.norm(), c = n.x();
    if (s < 1e-12) {
      // n = +e_x: identity; n = -e_x: a half turn about e_z.
      R = (c > 0.0) ? Mat<3>::Identity() : Mat<3>(Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal());
    } else {
      const Vec<3> k = axis / s;
      Mat<3> K;
      K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
      R = c * Mat<3>::Identity() + s * K + (1.0 - c) * k * k.transpose();
    }
  }
  return R;
}

namespace {

// Per-thread sums at one particle's mirror points (G-StoP), kept between calls so that a step
// allocates nothing once the largest stamp has been seen.
template <int D>
struct MirrorSums {
  std::vector<double> x[D], u[D], support;  // per mirror point, padded to a multiple of four
  void resize(std::size_t points) {
    if (support.size() >= points) return;
    support.resize(points);
    for (int a = 0; a < D; ++a) x[a].resize(points), u[a].resize(points);
  }
};

template <int D>
MirrorSums<D>& mirror_sums() {
  thread_local MirrorSums<D> sums;
  return sums;
}

// G-StoP's lateral stamp indices (a, b), |a| <= half, |b| <= half_b, grouped by reach: set k holds,
// in the order a, then b, the pairs whose (a^2 + b^2) l0^2 is one of the k smallest distinct values.
struct ReachSets {
  std::vector<double> value;            // m^2, the distinct (a^2 + b^2) l0^2, ascending
  std::vector<int> start;               // set k is pairs[start[k], start[k + 1])
  std::vector<std::array<int, 2>> pairs;
  std::array<double, 3> built_for{-1.0, -1.0, -1.0};  // (half, half_b, l0) of the sets held

  // The sets depend on the model alone: a build for the same model keeps them.
  void build(int half, int half_b, double l0) {
    const std::array<double, 3> key{static_cast<double>(half), static_cast<double>(half_b), l0};
    if (key == built_for) return;
    built_for = key;
    auto lateral2 = [&](int a, int b) { return (a * a + b * b) * l0 * l0; };  // the expression the reach test always used
    value.clear();
    for (int a = -half; a <= half; ++a)
      for (int b = -half_b; b <= half_b; ++b) value.push_back(lateral2(a, b));
    std::sort(value.begin(), value.end());
    value.erase(std::unique(value.begin(), value.end()), value.end());
    start.assign(1, 0);
    start.push_back(0);  // set 0: no pair
    pairs.clear();
    for (std::size_t k = 1; k <= value.size(); ++k) {
      for (int a = -half; a <= half; ++a)
        for (int b = -half_b; b <= half_b; ++b)
          if (lateral2(a, b) <= value[k - 1]) pairs.push_back({a, b});
      start.push_back(static_cast<int>(pairs.size()));
    }
  }
  int size(int k) const { return start[static_cast<std::size_t>(k) + 1] - start[static_cast<std::size_t>(k)]; }
  std::span<const std::array<int, 2>> pairs_of(int k) const {
    return {pairs.data() + start[static_cast<std::size_t>(k)], static_cast<std::size_t>(size(k))};
  }
};

// G-StoP (Shin & Park 2023, section 3.3): a lattice of virtual wall particles stamped behind the
// nearest polygon of each contact. "paper": the 3x3 (3 in 2D) lattice of eq. 32 in the plane that
// mirrors i through the wall, r_k - r_i = 2 n_i + l0 (a t1 + b t2). "layered": the fluid lattice
// continued behind the wall in wall-parallel layers at depths (0.5 + m) l0, so that particles 1-2 l0
// from the wall also see a full support. Virtual pressure (eq. 33): P_k = P_i + rho (g - a_wall).(r_k - r_i).
template <int D>
class GStoP final : public WallModel<D> {
 public:
  const char* name() const override { return "gstop"; }

  int points_per_contact(const Model<D>& model) const override {
    if (model.options.stamp == "paper") return D == 2 ? 3 : 9;
    const int layers = layer_count(model), half = lateral_reach(model);
    const int side = 2 * half + 1;
    return layers * (D == 2 ? side : side * side);
  }

  void build(const Model<D>& model, const WallSet<D>& walls, const std::vector<Vec<D>>& positions,
             const std::vector<Vec<D>>& velocities, const NeighbourList& list, const WallContacts<D>& contacts,
             VirtualPoints<D>& out) const override {
    const std::size_t n = positions.size();
    const bool paper = model.options.stamp == "paper";
    const int layers = paper ? 1 : layer_count(model);
    const int half = paper ? 1 : lateral_reach(model);
    const double l0 = model.l0, re = model.re, re2 = re * re, rho = model.fluid.density;
    // A point at |off| = re to round-off may pass the build's w > 0 test: count it too.
    constexpr double kSlotSlack = 1e-9;
    // Slots per particle: the stamp points within re of it (the only ones that can be kept). In 3D
    // the layered stamp has 50 points per contact and at most 22 lie within re, so reserving the
    // full stamp held most of a near-wall particle's memory in empty slots.
    // A stamp point's depth behind i (m, layer m) and whether it can lie within re, from its
    // lattice indices alone: the slot count and the build's first test, one expression for both.
    auto depth_of = [&](double d, int m) { return paper ? 2.0 * d : d + (0.5 + m) * l0; };
    const double slot_reach2 = re2 * (1.0 + kSlotSlack) * (1.0 + kSlotSlack);
    // The lateral index pairs (a, b) a layer keeps. Its reach test, depth^2 + (a^2 + b^2) l0^2 <
    // slot_reach2, is monotone in the second term (a floating-point sum does not fall as a term
    // grows), so the pairs that pass are those whose (a^2 + b^2) l0^2 is among the first k of the
    // distinct values in ascending order. Each of these few sets is listed once a build in the
    // loop's order (a, then b): a layer finds its k with a handful of tests and walks its set,
    // where testing every pair made the branch that kept or skipped it a fifth of the build (perf).
    // The same pairs come in the same order as from the full loop, so the points do too.
    const int side_b = D == 3 ? 2 * half + 1 : 1;
    reach_.build(half, side_b / 2, l0);
    const ReachSets& reach = reach_;
    // How many of the distinct lateral values a layer at this depth reaches.
    auto reach_sets = [&](double depth) {
      const double dd = depth * depth;
      int k = 0;
      while (k < static_cast<int>(reach.value.size()) && dd + reach.value[static_cast<std::size_t>(k)] < slot_reach2) ++k;
      return k;
    };
    out.layout(n, [&](std::size_t i) {
      int slots = 0;
      for (int c = 0; c < contacts.count[i]; ++c) {
        const double d = contacts.of(i)[c].distance;
        for (int m = 0; m < layers; ++m) slots += reach.size(reach_sets(depth_of(d, m)));
      }
      return slots;
    }, &near_);
    // The loop below runs over the particles with slots alone (near_, in order). Over all
    // particles, guided chunks split the work by index, and the near-wall particles (a third of the
    // glass's) do not lie evenly along the Morton order: two threads ran the glass's wall terms
    // 1.35x faster than one, against 1.6x for its operators.
    parallel_for(near_.size(), [&](std::size_t slot) {
      const auto i = static_cast<std::size_t>(near_[slot]);
      // 1. The stamp points within re and not behind a nearer contact's plane, with the start of
      // their mirror sums (i's own term), written into the thread's scratch, which steps 2 and 3
      // read.
      const int first = out.offsets[i];
      int k = first;
      constexpr int lanes = detail::kLanes;
      MirrorSums<D>& sums = mirror_sums<D>();
      {
        const int slots = out.offsets[i + 1] - first;
        sums.resize(static_cast<std::size_t>(lanes * ((slots + lanes - 1) / lanes)));
      }
      const auto& cs = contacts.of(i);
      // In an acute corner the mirror test does not apply: the fluid there is itself a thin wedge,
      // so the mirror images, even reflected through both walls, find little support and most of
      // the stamp would be dropped. The tip particle then lacks up to two thirds of its number
      // density and its pressure swings by 10^4 Pa a step (see kAcuteCornerCos).
      bool acute_corner = false;
      for (int c = 0; c < contacts.count[i]; ++c)
        for (int e = 0; e < c; ++e) acute_corner = acute_corner || cs[c].normal.dot(cs[e].normal) < kAcuteCornerCos;
      Vec<D> u_wall[kMaxContacts];
      for (int c = 0; c < contacts.count[i]; ++c) {
        const Vec<D>& nh = cs[c].normal;
        const double d = cs[c].distance;
        const Mat<D> frame = stamp_frame<D>(nh);
        const Vec<D> wall_point = positions[i] + d * nh;
        const Vec<D> g_apparent = model.gravity - walls.acceleration(cs[c].wall, wall_point);
        u_wall[c] = walls.velocity(cs[c].wall, wall_point);
        for (int m = 0; m < layers; ++m) {
          const double depth = depth_of(d, m);
          // Most of a layered stamp lies beyond re (28 of 50 points a contact in 3D): only the
          // pairs within reach are walked. The kernel test below keeps only |off| < re; the 1e-9
          // margin only has to cover the rounding of off.
          const int set = reach_sets(depth);
          for (const auto& [a, b] : reach.pairs_of(set)) {
            Vec<D> lateral = a * l0 * frame.col(1);
            if constexpr (D == 3) lateral += b * l0 * frame.col(2);
            const Vec<D> off = depth * nh + lateral;
            const double w = kernel_weight(off.norm(), re);
            if (w <= 0.0) continue;
            bool covered = false;  // behind an earlier (nearer) contact's plane: already stamped there
            for (int e = 0; e < c && !covered; ++e) covered = off.dot(cs[e].normal) > cs[e].distance;
            if (covered) continue;
            // Reflection through the wall plane (eq. 35); at a corner a mirror that lands behind
            // another contact's plane is reflected through that one too.
            Vec<D> mirror = off - 2.0 * (off.dot(nh) - d) * nh;
            for (int e = 0; e < contacts.count[i]; ++e) {
              if (e == c) continue;
              const double behind = mirror.dot(cs[e].normal) - cs[e].distance;
              if (behind > 0.0) mirror -= 2.0 * behind * cs[e].normal;
            }
            out.offset[k] = off;
            out.weight[k] = w;
            out.source[k] = -1;
            out.pressure_offset[k] = rho * g_apparent.dot(off);
            out.contact[k] = static_cast<std::int8_t>(c);
            // The mirror sums start from i itself (step 2 adds the neighbours).
            const auto q = static_cast<std::size_t>(k - first);
            const double wm = kernel_weight_squared(mirror.squaredNorm(), re2);
            sums.support[q] = wm;
            for (int ax = 0; ax < D; ++ax) {
              sums.x[ax][q] = positions[i][ax] + mirror[ax];
              sums.u[ax][q] = wm * velocities[i][ax];
            }
            ++k;
          }
        }
      }
      const int m = k - first;
      if (m == 0) {
        out.count[i] = 0;
        return;
      }
      // 2. The kernel sum at every mirror point, in one pass over i's neighbours: its total is the
      // support that fades the point in, and with the velocities it is the Shepard average of the fluid velocity
      // there (eq. 36, normalised as eq. 25). Squared distances, no square root; the inner loop
      // runs over the points, contiguous, so it vectorises (engine/kernel_sums.hpp: four points at
      // a time, in AVX2 registers where the CPU has them, the same bits either way). The count is
      // padded to a multiple of four with points far from everything, whose weights are zero.
      const int groups = (m + lanes - 1) / lanes;
      constexpr double kFar = 1e30;  // m: no particle lies within re of it
      for (int p = m; p < lanes * groups; ++p) {
        const auto q = static_cast<std::size_t>(p);
        sums.support[q] = 0.0;
        for (int a = 0; a < D; ++a) sums.x[a][q] = kFar, sums.u[a][q] = 0.0;
      }
      detail::MirrorSumArgs args;
      args.positions = positions.data()->data();
      args.velocities = velocities.data()->data();
      args.neighbours = list.index.data() + list.begin(i);
      args.count = list.end(i) - list.begin(i);
      args.groups = groups;
      args.support = sums.support.data();
      for (int a = 0; a < 3; ++a) {
        args.x[a] = sums.x[a < D ? a : D - 1].data();
        args.u[a] = sums.u[a < D ? a : D - 1].data();
      }
      args.inv_re2 = 1.0 / re2;
      detail::add_mirror_sums<D>(args);
      // 3. Keep the points whose mirror lies in fluid, in order, their weights faded by the
      // support, with the no-slip velocity: the mean of u_k and u(r_k') is u_wall.
      auto at = [](const std::vector<double>& v, int p) { return v[static_cast<std::size_t>(p)]; };
      k = first;
      for (int p = 0; p < m; ++p) {
        const double total = at(sums.support, p);
        const double fade = acute_corner ? 1.0 : mirror_fade(total / (1.0 + model.n0));
        if (fade <= 0.0) continue;
        const int from = first + p;
        if (k != from) {
          out.offset[k] = out.offset[from];
          out.weight[k] = out.weight[from];
          out.pressure_offset[k] = out.pressure_offset[from];
          out.contact[k] = out.contact[from];
        }
        // An acute corner's point may keep a mirror with no fluid around it: it then takes i's
        // own velocity, as the nearest fluid there is.
        Vec<D> u_fluid = velocities[i];
        if (total > kMirrorSupportFloor * (1.0 + model.n0))
          for (int a = 0; a < D; ++a) u_fluid[a] = at(sums.u[a], p) / total;
        out.velocity[k] = 2.0 * u_wall[out.contact[k]] - u_fluid;
        out.weight[k] *= fade;
        ++k;
      }
      out.count[i] = k - first;
    });
  }

 private:
  static int layer_count(const Model<D>& m) { return static_cast<int>(std::ceil(m.re / m.l0 - 0.5)); }
  // Scratch of build (one thread calls it at a time): kept so that a step allocates nothing.
  mutable ReachSets reach_;
  mutable std::vector<int> near_;
  static int lateral_reach(const Model<D>& m) { return static_cast<int>(std::floor(m.re / m.l0)); }
};

// ERP, the explicitly represented polygon wall (Mitsume et al. 2015; Shin & Park 2023, section
// 3.2): each fluid neighbour j of i (and i itself) is mirrored through the plane of each contact,
// r_j' = q + R (r_j - q) with R = I - 2 n (x) n (eq. 27-28). The mirror carries j's pressure with
// the hydrostatic difference between its two positions, P_j' = P_j + rho (g - a_wall).(r_j' - r_j)
// (eq. 29), and j's velocity reflected for no-slip, u_j' = 2 u_wall - u_j (eq. 30). Unlike G-StoP
// its points depend on fluid particles (the PPE matrix is then not symmetric: BiCGSTAB), and
// where fluid is scarce (an acute corner) so are they: the weakness the paper measures.
template <int D>
class Erp final : public WallModel<D> {
 public:
  const char* name() const override { return "erp"; }
  int points_per_contact(const Model<D>&) const override { return -1; }  // depends on the neighbours

  void build(const Model<D>& model, const WallSet<D>& walls, const std::vector<Vec<D>>& positions,
             const std::vector<Vec<D>>& velocities, const NeighbourList& list, const WallContacts<D>& contacts,
             VirtualPoints<D>& out) const override {
    const std::size_t n = positions.size();
    out.layout(n, [&](std::size_t i) { return contacts.count[i] * (list.end(i) - list.begin(i) + 1); });
    const double re = model.re, rho = model.fluid.density;
    parallel_for(n, [&](std::size_t i) {
      int k = out.offsets[i];
      const auto& cs = contacts.of(i);
      for (int c = 0; c < contacts.count[i]; ++c) {
        const Vec<D>& nh = cs[c].normal;
        const Vec<D> q = positions[i] + cs[c].distance * nh;  // the wall point nearest i
        const Mat<D> R = reflection_matrix<D>(nh);
        const Vec<D> g_apparent = model.gravity - walls.acceleration(cs[c].wall, q);
        const Vec<D> u_wall = walls.velocity(cs[c].wall, q);
        auto mirror_of = [&](int j) {
          const Vec<D> rel = positions[j] - q;
          if (rel.dot(nh) >= 0.0) return;  // on or behind the wall: nothing to mirror
          const Vec<D> image = q + R * rel;
          const Vec<D> off = image - positions[i];
          const double w = kernel_weight(off.norm(), re);
          if (w <= 0.0) return;
          for (int e = 0; e < c; ++e)
            if (off.dot(cs[e].normal) > cs[e].distance) return;  // behind an earlier wall: already mirrored there
          out.offset[k] = off;
          out.weight[k] = w;
          out.source[k] = j;
          out.pressure_offset[k] = rho * g_apparent.dot(image - positions[j]);
          out.velocity[k] = 2.0 * u_wall - velocities[j];
          out.contact[k] = static_cast<std::int8_t>(c);
          ++k;
        };
        mirror_of(static_cast<int>(i));
        for (int s = list.begin(i); s < list.end(i); ++s) mirror_of(list.index[s]);
      }
      out.count[i] = k - out.offsets[i];
    });
  }
};

}  // namespace

template <int D>
Mat<D> reflection_matrix(const Vec<D>& n) {
  return Mat<D>::Identity() - 2.0 * n * n.transpose();
}

std::vector<std::string> wall_model_names() { return {"gstop", "erp"}; }

template <int D>
std::unique_ptr<WallModel<D>> make_wall_model(const std::string& name) {
  if (name == "gstop") return std::make_unique<GStoP<D>>();
  if (name == "erp") return std::make_unique<Erp<D>>();
  std::string known;
  for (const auto& k : wall_model_names()) known += (known.empty() ? "" : ", ") + k;
  throw InputError(fmt::format("simulation.wall_model = \"{}\" is unknown; known wall models: {}", name, known));
}

template class WallSet<2>;
template class WallSet<3>;
template struct WallContacts<2>;
template struct WallContacts<3>;
template WallQueryStats update_contacts<2>(const WallSet<2>&, const Model<2>&, const std::vector<Vec<2>>&, WallContacts<2>&, const std::vector<std::uint8_t>*);
template WallQueryStats update_contacts<3>(const WallSet<3>&, const Model<3>&, const std::vector<Vec<3>>&, WallContacts<3>&, const std::vector<std::uint8_t>*);
template GuardStats stop_crossings<2>(const WallSet<2>&, const Model<2>&, const WallContacts<2>&, const std::vector<Vec<2>>&, std::vector<Vec<2>>&, std::vector<Vec<2>>&);
template GuardStats stop_crossings<3>(const WallSet<3>&, const Model<3>&, const WallContacts<3>&, const std::vector<Vec<3>>&, std::vector<Vec<3>>&, std::vector<Vec<3>>&);
template GuardStats keep_clearance<2>(const WallSet<2>&, const Model<2>&, const std::vector<Vec<2>>&, std::vector<Vec<2>>&, std::vector<Vec<2>>&, WallContacts<2>&);
template GuardStats keep_clearance<3>(const WallSet<3>&, const Model<3>&, const std::vector<Vec<3>>&, std::vector<Vec<3>>&, std::vector<Vec<3>>&, WallContacts<3>&);
template Mat<2> reflection_matrix<2>(const Vec<2>&);
template Mat<3> reflection_matrix<3>(const Vec<3>&);
template Mat<2> stamp_frame<2>(const Vec<2>&);
template Mat<3> stamp_frame<3>(const Vec<3>&);
template std::unique_ptr<WallModel<2>> make_wall_model<2>(const std::string&);
template std::unique_ptr<WallModel<3>> make_wall_model<3>(const std::string&);

}  // namespace slosh::engine
