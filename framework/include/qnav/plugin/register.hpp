#pragma once
// Self-registration of plugin classes. Put one macro next to each plugin class, in its .cpp:
//
//   class OrbMatcher : public qnav::FeatureMatcher {
//    public:
//     static qnav::ParamList parameters();
//     OrbMatcher(const qnav::Params& params, const qnav::PluginContext& context);
//     ...
//   };
//   QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, OrbMatcher, "orb", "ORB keypoints, ratio test, RANSAC");
//
// QNAV_REGISTER_ORACLE_PLUGIN does the same for a plugin that reads simulator ground truth;
// a config may use it only with `oracle: true` on that stage.
#include "qnav/abi.hpp"
#include <type_traits>

#include "qnav/plugin/registry.hpp"

namespace qnav::detail {

// Called from plugin libraries during dlopen. The first argument is the ABI version the
// plugin was compiled against; a mismatch refuses the whole library before `info` is used.
// This signature is frozen across ABI versions.
void submit_registration(int abi_version, PluginInfo&& info);

template <class StageT, class ClassT>
struct Registrar {
  Registrar(int abi, const char* type, const char* description, bool oracle) {
    static_assert(std::is_base_of_v<StageT, ClassT>, "the plugin class must derive from its stage interface");
    PluginInfo info;
    info.stage = StageT::kStageName;
    info.type = type;
    info.description = description;
    info.oracle = oracle;
    info.parameters = [] { return ClassT::parameters(); };
    info.factory = [](const Params& p, const PluginContext& c) -> Plugin* {
      return static_cast<StageT*>(new ClassT(p, c));
    };
    submit_registration(abi, std::move(info));
  }
};

}  // namespace qnav::detail

#define QNAV_DETAIL_CONCAT2(a, b) a##b
#define QNAV_DETAIL_CONCAT(a, b) QNAV_DETAIL_CONCAT2(a, b)
#define QNAV_DETAIL_REGISTER(StageT, ClassT, TypeName, Description, Oracle)                                  \
  namespace {                                                                                               \
  const ::qnav::detail::Registrar<StageT, ClassT> QNAV_DETAIL_CONCAT(qnav_registrar_, __LINE__){            \
      QNAV_ABI_VERSION, TypeName, Description, Oracle};                                                     \
  }

#define QNAV_REGISTER_PLUGIN(StageT, ClassT, TypeName, Description) \
  QNAV_DETAIL_REGISTER(StageT, ClassT, TypeName, Description, false)
#define QNAV_REGISTER_ORACLE_PLUGIN(StageT, ClassT, TypeName, Description) \
  QNAV_DETAIL_REGISTER(StageT, ClassT, TypeName, Description, true)
