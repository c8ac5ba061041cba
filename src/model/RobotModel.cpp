#include "model/RobotModel.h"

namespace crawlsim {

double RobotModel::totalMass() const {
  if (urdf) return urdf->urdf.calcTotalMass();
  return torso.pelvis_mass + torso.trunk_mass + torso.head_mass +
         2 * (upper_arm.mass + forearm.mass + thigh.mass + shank.mass);
}

}  // namespace crawlsim
