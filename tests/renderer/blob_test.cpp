// The random blob: closed, consistently oriented, star-shaped about the origin and therefore
// free of self-intersection (the argument in renderer/blob.hpp, checked premise by premise),
// over the corners of its allowed parameter range.
#include "renderer/blob.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "renderer/geometry.hpp"
#include "renderer/primitives.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus;
using namespace apparatus::renderer;
using core::Vec3;

namespace {

// Signed solid angle of the cone over triangle (a, b, c) seen from the origin (Van Oosterom and
// Strackee 1983); positive when a, b, c run counter-clockwise seen from outside.
double signedSolidAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  double la = length(a), lb = length(b), lc = length(c);
  double numerator = dot(a, cross(b, c));
  double denominator = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  return 2 * std::atan2(numerator, denominator);
}

double signedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const Triangle& t : m.triangles)
    v += dot(Vec3(m.positions[t[0]]), cross(Vec3(m.positions[t[1]]), Vec3(m.positions[t[2]]))) / 6;
  return v;
}

}  // namespace

TEST_CASE("icosphere is a closed, outward-oriented sphere mesh", "[renderer][blob]") {
  for (int level : {0, 1, 3}) {
    TriangleMesh m = makeIcosphere(level);
    CHECK(m.triangles.size() == 20u << (2 * level));
    CHECK(m.positions.size() == 10u * (1u << (2 * level)) + 2);
    MeshTopology topo = analyzeTopology(m);
    CHECK(topo.closedOrientedManifold());
    CHECK(topo.eulerCharacteristic() == 2);
    CHECK(signedVolume(m) > 0);
    for (const auto& p : m.positions) CHECK(length(Vec3(p)) == Approx(1.0).margin(1e-6));
  }
}

TEST_CASE("blob noise is bounded by one and its gradient matches finite differences",
          "[renderer][blob]") {
  BlobNoise noise(7, 6);
  core::Pcg32 rng(1);
  double maxAbs = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 u = normalize(
        Vec3{2 * rng.nextDouble() - 1, 2 * rng.nextDouble() - 1, 2 * rng.nextDouble() - 1});
    double v = noise.value(u);
    maxAbs = std::max(maxAbs, std::abs(v));
    Vec3 g = noise.gradient(u);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Vec3 e;
      e[k] = h;
      double fd = (noise.value(u + e) - noise.value(u - e)) / (2 * h);
      CHECK(g[k] == Approx(fd).margin(1e-5));
    }
  }
  CHECK(maxAbs <= 1.0);
  CHECK(maxAbs > 0.2);  // not degenerate
}

TEST_CASE("blob is watertight and star-shaped, hence free of self-intersection",
          "[renderer][blob]") {
  struct Case {
    std::uint64_t seed;
    double bumpiness;
    int detail;
  };
  const Case cases[] = {{1, 0.0, 1},
                        {2, kMaxBumpiness, 1},
                        {3, kMaxBumpiness, 6},
                        {4, 0.25, 3},
                        {99, kMaxBumpiness, 4}};
  for (const Case& c : cases) {
    CAPTURE(c.seed, c.bumpiness, c.detail);
    BlobParams params{c.seed, c.bumpiness, c.detail, 4};
    TriangleMesh blob = makeBlob(params);
    TriangleMesh base = makeIcosphere(4);
    REQUIRE(blob.triangles == base.triangles);

    // Premise 1: a closed, consistently oriented surface of sphere topology.
    MeshTopology topo = analyzeTopology(blob);
    CHECK(topo.closedOrientedManifold());
    CHECK(topo.eulerCharacteristic() == 2);

    // Premise 2: every vertex lies on the ray of its base direction, strictly away from the
    // origin, with a radius within the bound the noise allows.
    double minR = 1e9, maxR = 0;
    for (std::size_t i = 0; i < blob.positions.size(); ++i) {
      Vec3 p(blob.positions[i]), u(base.positions[i]);
      double r = length(p);
      minR = std::min(minR, r);
      maxR = std::max(maxR, r);
      CHECK(length(cross(normalize(p), u)) < 1e-5);
      CHECK(dot(p, u) > 0);
    }
    CHECK(maxR == Approx(1.0).margin(1e-6));
    CHECK(minR >= (1 - c.bumpiness) / (1 + c.bumpiness) - 1e-6);

    // Premise 3: the cones over the triangles tile the sphere of directions exactly once:
    // every cone is positively oriented and their solid angles add up to 4 pi.
    double total = 0, smallest = 1e9;
    for (const Triangle& t : blob.triangles) {
      double omega = signedSolidAngle(Vec3(blob.positions[t[0]]), Vec3(blob.positions[t[1]]),
                                      Vec3(blob.positions[t[2]]));
      smallest = std::min(smallest, omega);
      total += omega;
    }
    CHECK(smallest > 0);
    CHECK(total == Approx(4 * core::kPi).epsilon(1e-9));
    CHECK(signedVolume(blob) > 0);
  }
}

TEST_CASE("every ray from the blob's centre crosses its surface exactly once", "[renderer][blob]") {
  BlobParams params{5, kMaxBumpiness, 5, 5};
  Geometry geometry(BlobShape(params), {});
  core::Pcg32 rng(11);
  for (int i = 0; i < 2000; ++i) {
    double z = 2 * rng.nextDouble() - 1, phi = 2 * core::kPi * rng.nextDouble();
    double s = std::sqrt(1 - z * z);
    Vec3 d{s * std::cos(phi), s * std::sin(phi), z};
    SurfaceHit hit;
    REQUIRE(geometry.intersect({{0, 0, 0}, d}, hit));
    // From the origin the first hit is seen from inside: the outward normal faces along d.
    CHECK(dot(hit.geometricNormal, d) > 0);
    SurfaceHit again;
    CHECK_FALSE(geometry.intersect({hit.position + d * 1e-4, d}, again));
  }
}

TEST_CASE("blob shading normals follow the surface", "[renderer][blob]") {
  TriangleMesh blob = makeBlob({8, 0.4, 3, 6});
  TriangleMesh faceted = blob;
  computeSmoothNormals(faceted);
  double worst = 1;
  for (std::size_t i = 0; i < blob.normals.size(); ++i) {
    CHECK(length(Vec3(blob.normals[i])) == Approx(1.0).margin(1e-6));
    worst = std::min(worst, dot(Vec3(blob.normals[i]), Vec3(faceted.normals[i])));
  }
  CHECK(worst > 0.995);  // analytic and mesh-averaged normals agree within ~6 degrees
}

TEST_CASE("blob is reproducible from its seed and rejects parameters out of range",
          "[renderer][blob]") {
  TriangleMesh a = makeBlob({42, 0.3, 3, 3}), b = makeBlob({42, 0.3, 3, 3}),
               c = makeBlob({43, 0.3, 3, 3});
  CHECK(a.positions == b.positions);
  CHECK(a.positions != c.positions);
  CHECK_THROWS_AS(makeBlob({1, kMaxBumpiness + 0.01, 3, 4}), core::Error);
  CHECK_THROWS_AS(makeBlob({1, -0.1, 3, 4}), core::Error);
  CHECK_THROWS_AS(makeBlob({1, 0.2, 0, 4}), core::Error);
  CHECK_THROWS_AS(makeBlob({1, 0.2, 3, 9}), core::Error);
  try {
    makeBlob({1, 0.9, 3, 4});
    FAIL("no error");
  } catch (const core::Error& e) {
    CHECK(e.code() == "shape.bad-parameter");
  }
}

TEST_CASE("rays that Geometry::cannotHit rules out never hit", "[renderer][blob]") {
  // The integrator skips Embree for camera rays cannotHit rules out, so the test must be
  // conservative: whatever Embree hits, cannotHit lets through. Rays start 1.02 to 12 times
  // the object's radius from the origin and aim at points near its surface, many of them
  // grazing its silhouette.
  std::vector<Shape> shapes = {BlobShape{7, kMaxBumpiness, 6, 5}, SphereShape{},
                               PlateShape{0.5, 2.0, 16}};
  for (const Shape& shape : shapes) {
    Geometry geometry(shape, ObjectPose{10, 20, 30});
    const double radius = geometry.mesh() ? boundingRadius(*geometry.mesh()) : 1.0;
    core::Pcg32 rng(5);
    int ruledOut = 0, hits = 0;
    for (int i = 0; i < 20000; ++i) {
      auto randomUnit = [&] {
        for (;;) {
          Vec3 v{2 * rng.nextDouble() - 1, 2 * rng.nextDouble() - 1, 2 * rng.nextDouble() - 1};
          double l = length(v);
          if (l > 0.1 && l <= 1) return v / l;
        }
      };
      double distance = radius * (1.02 + 11 * rng.nextDouble());
      Vec3 origin = randomUnit() * distance;
      Vec3 target = randomUnit() * (radius * (0.6 + 0.5 * rng.nextDouble()));
      Ray ray{origin, normalize(target - origin)};
      SurfaceHit hit;
      bool hitSomething = geometry.intersect(ray, hit);
      bool cannot = geometry.cannotHit(ray);
      hits += hitSomething;
      ruledOut += cannot;
      if (hitSomething) REQUIRE_FALSE(cannot);
      // Rays pointing away from the object are always ruled out.
      CHECK(geometry.cannotHit(Ray{origin, normalize(origin)}));
    }
    CHECK(hits > 1000);
    CHECK(ruledOut > 1000);
  }
}

TEST_CASE("packets of camera rays find what single rays find", "[renderer][blob]") {
  // The integrator traces a pixel's camera rays 16 at a time (Geometry::intersectPacket).
  // Embree's packet kernels may round a hit's coordinates differently from its one-ray kernel
  // in the last bit, on rare rays; which rays hit, and where, must agree. Rays 16 to a pixel,
  // jittered, some lanes inactive, the last packet of each pixel partly filled.
  std::vector<Shape> shapes = {BlobShape{7, kMaxBumpiness, 6, 5}, SphereShape{},
                               PlateShape{0.5, 2.0, 16}};
  for (const Shape& shape : shapes) {
    Geometry geometry(shape, ObjectPose{10, 20, 30});
    Camera camera;
    camera.elevationDeg = 25;
    const int size = 48;
    CameraModel model(camera, size, size);
    core::Pcg32 rng(9);
    constexpr int kPacket = Geometry::kPacketRays;
    int hits = 0, exact = 0, compared = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const int count = (x + y) % 3 == 0 ? 7 : kPacket;
        Ray rays[kPacket];
        bool active[kPacket], found[kPacket];
        SurfaceHit packetHits[kPacket];
        for (int k = 0; k < count; ++k) {
          rays[k] = model.generate(x + rng.nextDouble(), y + rng.nextDouble());
          active[k] = rng.nextDouble() < 0.9;
          found[k] = true;  // must be overwritten
        }
        geometry.intersectPacket({rays, std::size_t(count)}, active, packetHits, found);
        for (int k = 0; k < count; ++k) {
          SurfaceHit single;
          const bool singleFound = geometry.intersect(rays[k], single);
          if (!active[k]) {
            REQUIRE_FALSE(found[k]);
            continue;
          }
          REQUIRE(found[k] == singleFound);
          if (!singleFound) continue;
          ++hits;
          const SurfaceHit& p = packetHits[k];
          CHECK(p.t == Approx(single.t).epsilon(1e-6));
          CHECK(length(p.position - single.position) < 1e-6);
          CHECK(length(p.shadingNormal - single.shadingNormal) < 1e-5);
          CHECK(dot(p.geometricNormal, single.geometricNormal) > 1 - 1e-9);
          ++compared;
          exact += p.t == single.t && p.position.x == single.position.x &&
                   p.position.y == single.position.y && p.position.z == single.position.z;
        }
      }
    CHECK(hits > 5000);
    // Nearly all agree to the bit.
    CHECK(exact > 0.99 * compared);
  }
}

TEST_CASE("clear sides: no vertex beyond a clear plane, and rays leaving one miss",
          "[renderer][blob]") {
  // The integrator does not trace shadow and continuation rays that leave a clear side
  // (Geometry::leavesObject). clearSidesOf must agree with a brute-force look at every vertex,
  // and such rays, traced all the same, must miss.
  std::vector<Shape> shapes = {BlobShape{7, kMaxBumpiness, 6, 3}, BlobShape{3, 0.25, 3, 4},
                               PlateShape{0.5, 2.0, 12}, PlateShape{0.0, 2.0, 8}};
  for (const Shape& shape : shapes) {
    const TriangleMesh mesh = buildShapeMesh(shape, {});
    const double tolerance = 1e-6;
    const std::vector<std::uint8_t> clear = clearSidesOf(mesh, tolerance);
    REQUIRE(clear.size() == mesh.triangles.size());
    int front = 0, back = 0;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Vec3 p0(mesh.positions[tri[0]]);
      const Vec3 n = normalize(
          cross(Vec3(mesh.positions[tri[1]]) - p0, Vec3(mesh.positions[tri[2]]) - p0));
      double highest = -1e300, lowest = 1e300;
      for (const auto& v : mesh.positions) {
        const double e = dot(n, Vec3(v) - p0);
        highest = std::max(highest, e);
        lowest = std::min(lowest, e);
      }
      // Clear means no vertex beyond the tolerance (and a little for float rounding); not
      // clear means some vertex is beyond it.
      if (clear[t] & 1) {
        REQUIRE(highest <= 1.5 * tolerance);
        ++front;
      } else {
        REQUIRE(highest > 0.5 * tolerance);
      }
      if (clear[t] & 2) {
        REQUIRE(lowest >= -1.5 * tolerance);
        ++back;
      } else {
        REQUIRE(lowest < -0.5 * tolerance);
      }
    }
    if (std::holds_alternative<BlobShape>(shape)) {
      // Most of a study blob lies on its convex hull (a bumpier one less), not all of it;
      // seen from inside, nothing.
      const bool bumpiest = std::get<BlobShape>(shape).bumpiness == kMaxBumpiness;
      CHECK(front > (bumpiest ? 0.05 : 0.5) * double(mesh.triangles.size()));
      CHECK(front < double(mesh.triangles.size()));
      CHECK(back == 0);
    } else if (std::get<PlateShape>(shape).curvature == 0) {
      CHECK(front == int(mesh.triangles.size()));  // flat: both sides of every triangle
      CHECK(back == int(mesh.triangles.size()));
    } else {
      CHECK(front + back == int(mesh.triangles.size()));  // curved: exactly one side
    }
    // Rays from random points of clear triangles into the clear side's half-space, as the
    // integrator would send them, traced anyway.
    Geometry geometry(shape, {});
    geometry.prepareClearSides();
    core::Pcg32 rng(3);
    int traced = 0;
    for (int i = 0; i < 20000; ++i) {
      const std::size_t t = rng.nextBounded(std::uint32_t(mesh.triangles.size()));
      if (!clear[t]) continue;
      const auto& tri = mesh.triangles[t];
      double a = rng.nextDouble(), b = rng.nextDouble();
      if (a + b > 1) {
        a = 1 - a;
        b = 1 - b;
      }
      const Vec3 p0(mesh.positions[tri[0]]), p1(mesh.positions[tri[1]]),
          p2(mesh.positions[tri[2]]);
      Vec3 ng = normalize(cross(p1 - p0, p2 - p0));
      if (!(clear[t] & 1)) ng = -ng;
      const Vec3 origin = p0 * (1 - a - b) + p1 * a + p2 * b + ng * geometry.rayEpsilon();
      Vec3 dir;
      do {
        dir = Vec3{2 * rng.nextDouble() - 1, 2 * rng.nextDouble() - 1, 2 * rng.nextDouble() - 1};
      } while (length(dir) > 1 || length(dir) < 1e-3);
      dir = normalize(dir);
      if (dot(dir, ng) < 0) dir = -dir;
      if (dot(dir, ng) == 0) continue;
      SurfaceHit hit;
      REQUIRE_FALSE(geometry.intersect({origin, dir}, hit));
      ++traced;
    }
    CHECK(traced > 1000);
    // Hits carry the flags once they are prepared, and none before.
    Geometry unprepared(shape, {});
    int flagged = 0, flaggedBefore = 0;
    for (int i = 0; i < 400; ++i) {
      const Ray down{Vec3{1.6 * rng.nextDouble() - 0.8, 1.6 * rng.nextDouble() - 0.8, 5},
                     Vec3{0, 0, -1}};
      SurfaceHit hit, before;
      if (!geometry.intersect(down, hit)) continue;
      REQUIRE(unprepared.intersect(down, before));
      flagged += hit.clearSides != 0;
      flaggedBefore += before.clearSides != 0;
    }
    CHECK(flagged > 10);
    CHECK(flaggedBefore == 0);
  }
}
