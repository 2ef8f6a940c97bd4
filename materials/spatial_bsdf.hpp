// Materials whose reflectance varies over the surface (SV-BRDFs, seed section 3.2.2).
//
// A `SpatialBsdf` is a Bsdf (its eval/pdf/sample give the material as seen from afar: the
// average over the surface, what analysis code and position-blind callers get) that can also
// build the BSDF of one shading point: `at(point, slot)`. The renderer calls `at` with the
// point's surface coordinates and the footprint of the pixel there (ray differentials), and
// shades with the result in the local frame whose +x axis is the surface's direction of
// increasing u (see SurfacePoint).
//
// Position-independent materials stay plain Bsdfs and never pay for any of this.
#pragma once

#include "core/error.hpp"
#include "materials/bsdf.hpp"

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace apparatus::materials {

// A point on a surface in the surface's own coordinates (u, v), with the footprint around it.
// Units are the surface's (the renderer uses object units; a material converts them with its
// own scale). The footprint is the parallelogram centred on (u, v) with edge vectors
// (dudx, dvdx) and (dudy, dvdy): one pixel step in raster x and in raster y.
//
// The local shading frame: z = shading normal, x = the tangent direction of increasing u,
// y = z × x. `jacobian` maps a direction (du, dv) of the (u, v) plane to local (x, y):
//   x = j00 du + j01 dv,  y = j10 du + j11 dv
// i.e. its columns are the local components of ∂p/∂u and ∂p/∂v. For an isometric
// parametrisation it is the identity.
struct SurfacePoint {
  double u = 0, v = 0;
  double dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
  double j00 = 1, j01 = 0, j10 = 0, j11 = 1;
  // No footprint is known (e.g. a secondary ray): the material uses its average over the
  // surface, as eval() of the SpatialBsdf itself does.
  bool farField = false;
};

// Room for one Bsdf built in place for a shading point, so the renderer allocates nothing
// per hit. Holds at most one object at a time.
class BsdfSlot {
 public:
  static constexpr std::size_t kCapacity = 3072;

  BsdfSlot() = default;
  BsdfSlot(const BsdfSlot&) = delete;
  BsdfSlot& operator=(const BsdfSlot&) = delete;
  ~BsdfSlot() { reset(); }

  template <typename T, typename... Args>
  T& emplace(Args&&... args) {
    static_assert(std::is_base_of_v<Bsdf, T>);
    static_assert(sizeof(T) <= kCapacity, "BsdfSlot is too small for this Bsdf");
    static_assert(alignof(T) <= alignof(std::max_align_t));
    reset();
    T* object = new (m_storage) T(std::forward<Args>(args)...);
    m_object = object;
    return *object;
  }
  void reset() {
    if (m_object) m_object->~Bsdf();
    m_object = nullptr;
  }
  const Bsdf* get() const { return m_object; }

 private:
  alignas(std::max_align_t) std::byte m_storage[kCapacity];
  Bsdf* m_object = nullptr;
};

class SpatialBsdf : public Bsdf {
 public:
  // The BSDF at `point`: either built in `slot` or a reference to an object that outlives the
  // call (e.g. the far-field material itself). Must be thread safe and deterministic.
  virtual const Bsdf& at(const SurfacePoint& point, BsdfSlot& slot) const = 0;
};

}  // namespace apparatus::materials
