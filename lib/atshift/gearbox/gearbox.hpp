#pragma once
// Gearbox: the topology and parameters of a planetary transmission, as declared in a gearbox
// file (docs/formats.md §2). A plain value type; everything derived from it (the
// matrices of (17), reduced gearboxes, kinematics) lives in other files.
//
// Indices: bodies, gearsets, shift elements and gears are numbered in file order. A gearset
// member or shift element fixed to the casing refers to kHousing instead of a body index.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "atshift/gearbox/element_actuator.hpp"

namespace atshift {

inline constexpr int kHousing = -1;

struct Body {
  std::string name;
  double inertia = 0.0;  ///< J_i [kg·m²]
  int line = 0;          ///< line in the source file (0: unknown)
};

enum class GearsetType { Simple, DoublePinion };

/// A planetary gearset. Kinematic constraint (docs/model.md §2, the paper's (6) times R):
///   simple:        S·w_sun + R·w_ring − (S+R)·w_carrier = 0
///   double pinion: R·w_ring − S·w_sun − (R−S)·w_carrier = 0
struct Gearset {
  std::string name;
  GearsetType type = GearsetType::Simple;
  int sun = kHousing, ring = kHousing, carrier = kHousing;  ///< body index or kHousing
  /// Lever arms [m]. For a set given by tooth counts the arms are in units of the ring's
  /// pitch radius (R = 1, S = z_sun/z_ring): tooth forces are then ring mesh torques [N·m].
  double sun_radius = 0.0, ring_radius = 0.0;
  bool given_as_teeth = false;
  long sun_teeth = 0, ring_teeth = 0;  ///< only when given_as_teeth
  int line = 0;
  /// The largest |F| (the set's tooth force of docs/model.md §3, the tangential force at each of
  /// its meshes, all planets together) a shift may put on it, in the unit of F (N with radii,
  /// N·m of ring mesh torque with teeth): a path constraint of the torque-controlled shift
  /// problems where given (docs/model.md §15, "Load limits"); empty: no limit.
  std::optional<double> tooth_force_limit;
  int tooth_force_limit_line = 0;  ///< its line in the gearbox file (0: built in code)

  double alpha() const { return sun_radius / ring_radius; }  ///< the paper's alpha_i = S/R
};

enum class ElementKind { Clutch, Brake };

/// A clutch joins two bodies; a brake holds one body to the housing. The element's torque
/// tau acts with +tau on `first` and −tau on `second` (a brake's second is kHousing).
struct ShiftElement {
  std::string name;
  ElementKind kind = ElementKind::Clutch;
  int first = kHousing;
  int second = kHousing;
  double capacity = 0.0;  ///< largest |tau| [N·m], engaged or slipping (with an actuator: C(p_max, 0))
  int line = 0;
  /// Its hydraulic actuator, when the file declares one (docs/model.md §19); without one the
  /// element's torque is commanded directly (the paper's assumption 5). After `line`, so that
  /// the aggregate initialisations {name, kind, first, second, capacity, line, ...} keep their meaning.
  std::optional<ElementActuator> actuator;
  /// Its slip for the given body speeds: w_first − w_second (w_first for a brake).
  double slip(const Eigen::Ref<const Eigen::VectorXd>& body_speeds) const {
    return body_speeds[first] - (second == kHousing ? 0.0 : body_speeds[second]);
  }
};

struct Gear {
  std::string name;
  std::vector<int> engaged;  ///< shift-element indices, in file order of the gear's list
  int line = 0;
};

struct Gearbox {
  std::string name;
  std::string source_file;  ///< path it was loaded from (empty when built in code)
  int input = 0;            ///< body driven by the turbine
  int output = 0;           ///< body driving the final drive
  std::vector<Body> bodies;
  std::vector<Gearset> gearsets;
  std::vector<ShiftElement> elements;
  std::vector<Gear> gears;

  int numBodies() const { return static_cast<int>(bodies.size()); }
  int numGearsets() const { return static_cast<int>(gearsets.size()); }
  int numElements() const { return static_cast<int>(elements.size()); }
  int numGears() const { return static_cast<int>(gears.size()); }

  /// Index by name, or -1 when there is none.
  int findBody(const std::string& name) const;
  int findElement(const std::string& name) const;
  int findGear(const std::string& name) const;
};

}  // namespace atshift
