#include "unfurl/robot/tool_force.hpp"

#include <Eigen/Eigenvalues>

namespace unfurl::robot {

namespace {

// Below this singular value (metres of tool motion per radian) a direction is left out.
constexpr double kMinLeverM = 0.05;

}  // namespace

ArmJoints holding_efforts_nm(const RobotModel& robot, Side side, const ArmJoints& q,
                             const Eigen::Vector3d& force_n) {
  const Eigen::Matrix<double, 3, kArmDof> linear = robot.tool_jacobian(side, q).topRows<3>();
  return -linear.transpose() * force_n;
}

Eigen::Vector3d tool_force_from_efforts_n(const RobotModel& robot, Side side, const ArmJoints& q,
                                          const ArmJoints& efforts_nm) {
  const Eigen::Matrix<double, 3, kArmDof> linear = robot.tool_jacobian(side, q).topRows<3>();
  // −Jᵥᵀ F = τ in the least-squares sense: (Jᵥ Jᵥᵀ) F = −Jᵥ τ, solved in Jᵥ Jᵥᵀ's eigenbasis
  // so that a direction the arm has no lever along drops out.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(linear * linear.transpose());
  const Eigen::Vector3d rhs = eigen.eigenvectors().transpose() * (-linear * efforts_nm);
  Eigen::Vector3d in_basis = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const double lambda = eigen.eigenvalues()[k];
    if (lambda > kMinLeverM * kMinLeverM) in_basis[k] = rhs[k] / lambda;
  }
  return eigen.eigenvectors() * in_basis;
}

}  // namespace unfurl::robot
