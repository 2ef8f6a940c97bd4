// Shading with a spatially varying material (materials::SpatialBsdf): the BSDF of a hit point,
// its tangent frame, and the footprint of the pixel there.
//
// Footprint: at the camera's first hit, the rays through the neighbouring raster positions
// (x + 1, y) and (x, y + 1) are intersected with the tangent plane of the hit (pbrt's ray
// differentials for a camera ray); their offsets dp/dx and dp/dy are expressed in (u, v) by
// least squares on ∂p/∂u, ∂p/∂v. The footprint is therefore one pixel, whatever the filter and
// sample count: the pixel filter spreads samples over the pixel and its neighbours, and the
// material integrates its pattern over one pixel around each sample.
// Later vertices (reflections of the object in itself) have no differentials: they use the
// material's far field (materials::SurfacePoint::farField), its average over the surface.
//
// Frame: x = ∂p/∂u made tangent to the shading normal and normalised, y = n × x, so anisotropic
// materials keep their directions on the surface.
#pragma once

#include "materials/spatial_bsdf.hpp"
#include "renderer/camera.hpp"
#include "renderer/surface_coords.hpp"

namespace apparatus::renderer {

struct SpatialShading {
  const materials::Bsdf* bsdf = nullptr;
  Vec3 s, t;  // tangent frame with the shading normal
  materials::SurfacePoint point;
};

// rayDx, rayDy: the camera rays one pixel to the right and one pixel down, or null for a hit
// with no footprint. ng, ns: geometric and shading normals facing the viewer.
SpatialShading shadeSpatial(const materials::SpatialBsdf& material,
                            const SurfaceParametrization& surface, const Vec3& position,
                            const Vec3& ng, const Vec3& ns, const Ray* rayDx, const Ray* rayDy,
                            materials::BsdfSlot& slot);

}  // namespace apparatus::renderer
