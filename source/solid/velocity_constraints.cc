#include <deal.II/base/mpi.h>
#include <deal.II/lac/vector.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/mesh/body.h>
#include <hyfrac/solid/solid_model.h>
#include <hyfrac/solid/velocity_constraints.h>

namespace hyfrac
{
  using namespace dealii;

  void
  VelocityConstraints::initialize(const SolidModel                  &solid,
                                  const std::vector<BodyParameters> &bodies)
  {
    nodes.clear();
    functions.clear();
    for (const auto &body : bodies)
    {
      auto function = std::make_unique<FunctionParser<3>>(3);
      function->initialize("x,y,z,t",
                           body.prescribed_velocity_function,
                           {{"pi", M_PI}},
                           /*time_dependent=*/true);
      functions.push_back(std::move(function));
    }
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
    {
      const BodyParameters &body = bodies[solid.node_body[n]];
      const std::uint64_t   ids  = solid.node_boundary_ids[n];
      Node node{n, solid.node_body[n], {{false, false, false}}, {}};
      if (body.prescribed_on_all_nodes
          || (body.prescribed_boundary_ids & ids) != 0)
        node.prescribed = body.prescribed_components;
      bool any = false;
      for (unsigned int d = 0; d < 3; ++d)
      {
        node.fixed[d] = (body.fixed_boundary_ids[d] & ids) != 0;
        any           = any || node.fixed[d] || node.prescribed[d];
      }
      if (any)
        nodes.push_back(node);
    }
    old_velocity.assign(3 * nodes.size(), 0);
    reaction_work.assign(nodes.size(), 0);
  }

  void
  VelocityConstraints::store_old_velocities(const SolidModel &solid)
  {
    for (unsigned int i = 0; i < nodes.size(); ++i)
      for (unsigned int d = 0; d < 3; ++d)
        old_velocity[3 * i + d]
          = solid.velocity.local_element(3 * nodes[i].node + d);
  }

  void
  VelocityConstraints::apply(SolidModel &solid, const double time)
  {
    Vector<double> value(3);
    for (unsigned int i = 0; i < nodes.size(); ++i)
    {
      const unsigned int n    = nodes[i].node;
      const double      *r    = &solid.reference_position[3 * n];
      const Node        &node = nodes[i];
      value                   = 0;
      if (node.prescribed[0] || node.prescribed[1] || node.prescribed[2])
      {
        functions[node.body]->set_time(time);
        functions[node.body]->vector_value(Point<3>(r[0], r[1], r[2]), value);
      }
      for (unsigned int d = 0; d < 3; ++d)
        if (node.prescribed[d] || node.fixed[d])
        {
          double &v = solid.velocity.local_element(3 * n + d);
          // The reaction changed the momentum by m (v_new - v_free); its
          // work is that times the mean velocity of the step.
          const double v_old  = old_velocity[3 * i + d];
          const double m      = solid.mass.local_element(3 * n + d);
          const double target = node.prescribed[d] ? value[d] : 0.0;
          reaction_work[i] += m * (target - v) * 0.5 * (v_old + target);
          v = target;
        }
    }
  }

  double
  VelocityConstraints::work(const SolidModel &solid) const
  {
    double sum = 0;
    for (const double w : reaction_work)
      sum += w;
    return Utilities::MPI::sum(sum, solid.communicator);
  }

  void
  VelocityConstraints::save(CheckpointWriter &out) const
  {
    out.put("constraints/old_velocity", old_velocity);
    out.put("constraints/reaction_work", reaction_work);
  }

  void
  VelocityConstraints::load(CheckpointReader &in)
  {
    in.get("constraints/old_velocity", old_velocity);
    in.get("constraints/reaction_work", reaction_work);
  }
} // namespace hyfrac
