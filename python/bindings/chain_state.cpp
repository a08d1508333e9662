// SPDX-License-Identifier: BSD-3-Clause
// Chain recipes: the factories' argument checks, the factories, the pickled state.
#include "chain_state.hpp"

#include "arguments.hpp"
#include "conversions.hpp"
#include "lifecycle.hpp"

namespace screwjet::python {

namespace {

const char* factoryName(ChainRecipe::Factory f) {
  switch (f) {
    case ChainRecipe::Factory::Spatial:
      return "spatial";
    case ChainRecipe::Factory::Body:
      return "body";
    case ChainRecipe::Factory::DH:
      return "dh";
  }
  return "body";
}

// The recipe of a chain built before recipes were kept: its body description.
ChainRecipe bodyDescription(const Chain& c) {
  ChainRecipe r;
  r.factory = ChainRecipe::Factory::Body;
  r.table = c.bodyScrews();
  for (int i = 0; i < c.dof(); ++i) {
    r.poses.push_back(c.relativePlacement(i).homogeneous());
    r.kinds.push_back(c.jointType(i));
  }
  r.pose = c.tip().homogeneous();
  return r;
}

}  // namespace

std::vector<JointType> parseKinds(const py::handle& kinds, const char* name) {
  std::vector<JointType> out;
  if (kinds.is_none()) return out;
  const char* choices = "'revolute', 'prismatic' or 'helical'";
  const std::vector<std::string> names =
      parseStrings(kinds, name, "None or a sequence of joint kinds (str)", choices);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& s = names[i];
    if (s == "revolute" || s == "R") {
      out.push_back(JointType::Revolute);
    } else if (s == "prismatic" || s == "P") {
      out.push_back(JointType::Prismatic);
    } else if (s == "helical" || s == "H") {
      out.push_back(JointType::Helical);
    } else {
      const std::string item = std::string(name) + "[" + std::to_string(i) + "]";
      wrongValue(item.c_str(), choices, py::str(s));
    }
  }
  return out;
}

ChainRecipe spatialRecipe(const py::handle& screws,
                          const py::handle& home,
                          const py::handle& body_poses,
                          const py::handle& kinds) {
  ChainRecipe r;
  r.factory = ChainRecipe::Factory::Spatial;
  r.table = screwSet(screws, "screws");
  const int n = int(r.table.cols());
  r.pose = matrix4(home, "home");
  if (!body_poses.is_none()) r.poses = poseStack(body_poses, "body_poses", n);
  r.kinds = parseKinds(kinds, "kinds");
  return r;
}

ChainRecipe bodyRecipe(const py::handle& screws,
                       const py::handle& offsets,
                       const py::handle& tip,
                       const py::handle& kinds) {
  ChainRecipe r;
  r.factory = ChainRecipe::Factory::Body;
  r.table = screwSet(screws, "screws");
  const int n = int(r.table.cols());
  r.poses = poseStack(offsets, "offsets", n);
  if (!tip.is_none()) r.pose = matrix4(tip, "tip");
  r.kinds = parseKinds(kinds, "kinds");
  return r;
}

ChainRecipe dhRecipe(const py::handle& table,
                     const py::handle& convention_arg,
                     const py::handle& joint_types,
                     const py::handle& tip) {
  ChainRecipe r;
  r.factory = ChainRecipe::Factory::DH;
  Array t = asArray(table, "table");
  requireShape(t, {-1, 4}, "table");
  requireFinite(t, "table");
  const char* conventions = "'standard' or 'modified'";
  const std::string convention = parseString(convention_arg, "convention", conventions);
  if (convention == "standard") {
    r.convention = DHConvention::Standard;
  } else if (convention == "modified") {
    r.convention = DHConvention::Modified;
  } else {
    wrongValue("convention", conventions, convention_arg);
  }
  const int n = int(t.shape(0));
  r.table = Eigen::Map<const RowMatrixX<double>>(t.data(), n, 4);
  for (JointType k : parseKinds(joint_types, "joint_types")) {
    if (k == JointType::Helical) {
      throw py::value_error("joint_types: DH rows are 'revolute' or 'prismatic', got 'helical'");
    }
    r.kinds.push_back(k);
  }
  if (!tip.is_none()) r.pose = matrix4(tip, "tip");
  return r;
}

PyChain buildChain(ChainRecipe r) {
  auto recipe = std::make_shared<const ChainRecipe>(std::move(r));
  switch (recipe->factory) {
    case ChainRecipe::Factory::Spatial:
      return PyChain(Chain::fromSpatial(recipe->table, *recipe->pose, recipe->poses, recipe->kinds),
                     recipe);
    case ChainRecipe::Factory::Body:
      return PyChain(Chain::fromBody(recipe->table, recipe->poses, recipe->pose, recipe->kinds),
                     recipe);
    case ChainRecipe::Factory::DH: {
      std::vector<bool> prismatic;
      for (JointType k : recipe->kinds) prismatic.push_back(k == JointType::Prismatic);
      const Eigen::Matrix<double, Eigen::Dynamic, 4> rows = recipe->table;
      return PyChain(chainFromDH<double>(rows, recipe->convention, prismatic, recipe->pose),
                     recipe);
    }
  }
  throw std::logic_error("buildChain: unknown factory");
}

py::tuple chainState(const PyChain& chain) {
  const ChainRecipe r = chain.recipe() ? *chain.recipe() : bodyDescription(chain.chain());
  const bool body = r.factory == ChainRecipe::Factory::Body;
  return py::make_tuple(
      1, factoryName(r.factory), stateMatrix(r.table),
      r.pose ? py::object(statePose(*r.pose)) : py::object(py::none()), statePoses(r.poses, body),
      stateKinds(r.kinds),
      r.factory == ChainRecipe::Factory::DH
          ? py::object(py::str(r.convention == DHConvention::Modified ? "modified" : "standard"))
          : py::object(py::none()));
}

PyChain chainFromState(const py::handle& state) {
  return rebuildFromState("Chain", [&] {
    const py::tuple t = checkedState(state, 7);
    const std::string name = stateFactory(t, {"spatial", "body", "dh"});
    if (name == "spatial") return buildChain(spatialRecipe(t[2], t[3], t[4], t[5]));
    if (name == "body") return buildChain(bodyRecipe(t[2], t[4], t[3], t[5]));
    return buildChain(dhRecipe(t[2], t[6], t[5], t[3]));
  });
}

}  // namespace screwjet::python
