#include "app/ModelInfoCommand.h"

#include <fmt/format.h>

#include <iostream>

#include "app/RunCommand.h"  // ExitCode
#include "model/UrdfReader.h"
#include "physics/UrdfMultibody.h"

namespace crawlsim {

int runModelInfo(const ModelInfoRequest& request) {
  try {
    const UrdfModel model = readUrdfFile(request.file);
    const UrdfMultibody multibody(model);
    SimTK::State state = multibody.getDefaultState();
    multibody.getSystem().realize(state, SimTK::Stage::Position);
    const SimTK::Vec3 com = multibody.getMatter().calcSystemMassCenterLocationInGround(state);
    std::cout << fmt::format("model: {}\nsource: {}\n", model.robot_name, model.source)
              << fmt::format("urdf: {} links, {} movable joints, {} fixed joints (merged)\n",
                             model.urdf_link_count, model.joints.size(), model.urdf_fixed_joint_count)
              << fmt::format("bodies: {}\ndof: {} (6 free root + {} joints)\n", model.bodies.size(),
                             multibody.getMatter().getNumMobilities(), model.joints.size())
              << fmt::format("mass_kg: {:.4f}\n", multibody.getMatter().calcSystemMass(state))
              << fmt::format("com_m (root frame, joints at 0): {:.5f} {:.5f} {:.5f}\n", com[0], com[1], com[2]);
    if (request.joints) {
      std::cout << "joint parent_body child_body lower_rad upper_rad effort velocity line\n";
      for (const UrdfJoint& j : model.joints)
        std::cout << fmt::format("{} {} {} {:.6g} {:.6g} {:.6g} {:.6g} {}\n", j.name,
                                 model.bodies[j.parent_body].name, model.bodies[j.child_body].name,
                                 j.lower, j.upper, j.effort, j.velocity, j.line);
    }
    return kExitOk;
  } catch (const ModelError& e) {
    std::cerr << "crawlsim: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace crawlsim
