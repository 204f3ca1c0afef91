// Synthetic volumes for tests, benchmarks and the default scene: no file needed, exact
// geometry known. All are F32 with values in [0, 1], spacing 1 and origin 0, and `source`
// names the phantom ("phantom:shepp-logan-64") for messages.
#pragma once
#include <array>
#include <cstdint>

#include "volume/volume.h"

namespace voltex {

// Every voxel `value` (any finite float).
Volume make_constant_cube(std::array<uint32_t, 3> dims, float value);

// An n^3 ball of `shells` concentric shells around the volume centre (n/2, n/2, n/2 in voxel
// units, voxel i's centre at i + 0.5). With R = n/2 and w = R/shells, a voxel whose centre is
// at distance r belongs to shell s = floor(r / w) (s = 0 innermost); shell s has the value
// (shells - s) / shells, so the core is 1 and the outermost shell 1/shells; outside R: 0.
Volume make_spherical_shells(uint32_t n, int shells);

// The 3D Shepp-Logan head phantom on n^3 voxels over the cube [-1, 1]^3 (x, y, z along the
// volume's axes): the ten-ellipsoid "Modified Shepp-Logan" table of Schabel's phantom3d.m,
// i.e. the 2D Shepp-Logan ellipses given a z extent, with Toft's higher-contrast values
// (Kak & Slaney's own 3D table differs; the "modified" one is what most tools call the 3D
// Shepp-Logan). Values: skull 1, brain 0.2, ventricles 0, small features 0.3-0.4; sums are
// clamped at 0 to drop rounding noise where ellipsoids cancel. Each ellipsoid is rotated
// about its own centre (zxz Euler angles), whereas phantom3d.m rotates before shifting, which
// moves its two ventricles slightly. Like the 2D original it is not exactly mirror symmetric:
// the ventricles differ in size and the small ellipsoids near y = -0.6 are not paired.
Volume make_shepp_logan_3d(uint32_t n);

}  // namespace voltex
