// SPDX-License-Identifier: BSD-3-Clause
// screwjet: higher-order kinematics of lower-pair chains (Müller 2014), header-only on Eigen.
//
// Conventions: a screw or twist is (w, v), angular part first. Frames: Spatial (Pinocchio
// WORLD), Body (LOCAL), Hybrid (LOCAL_WORLD_ALIGNED). Derivatives are stored compactly, one
// 6-vector per distinct nonzero entry, indexed by sorted multisets (see core/multiset.hpp).
// Model/data split: an immutable ChainTpl and a preallocated DataTpl; compute* functions fill
// the Data without allocating, value-returning forms allocate. Formulas cite docs/MATH.md.
#pragma once

#include "screwjet/version.hpp"
#include "screwjet/config.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/cancel.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/core/joint.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/core/dispatch.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/data.hpp"
#include "screwjet/model/fk_data.hpp"
#include "screwjet/model/dh.hpp"
#include "screwjet/model/time_data.hpp"
#include "screwjet/model/inertia.hpp"
#include "screwjet/model/dynamic_model.hpp"
#include "screwjet/model/dynamics_data.hpp"
#include "screwjet/model/loop.hpp"
#include "screwjet/model/tree.hpp"
#include "screwjet/model/tree_data.hpp"
#include "screwjet/model/tree_targets.hpp"
#include "screwjet/algorithm/kinematics.hpp"
#include "screwjet/algorithm/tree_kinematics.hpp"
#include "screwjet/algorithm/screw_derivatives.hpp"
#include "screwjet/algorithm/dense.hpp"
#include "screwjet/algorithm/tree_jacobians.hpp"
#include "screwjet/algorithm/tree_paths.hpp"
#include "screwjet/algorithm/time_derivatives.hpp"
#include "screwjet/algorithm/fk_derivatives.hpp"
#include "screwjet/algorithm/inverse_kinematics.hpp"
#include "screwjet/algorithm/motion_spaces.hpp"
#include "screwjet/algorithm/singularity_escape.hpp"
#include "screwjet/algorithm/loop_closure.hpp"
#include "screwjet/algorithm/local_mobility.hpp"
#include "screwjet/algorithm/newton_euler.hpp"
#include "screwjet/algorithm/mass_matrix.hpp"
#include "screwjet/algorithm/forward_dynamics.hpp"
#include "screwjet/algorithm/dynamics_derivatives.hpp"
#include "screwjet/algorithm/dynamics_time_derivatives.hpp"
#include "screwjet/algorithm/dynamics.hpp"
