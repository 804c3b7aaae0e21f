#ifndef hyfrac_output_frame_output_h
#define hyfrac_output_frame_output_h

#include <deal.II/base/mpi.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <string>
#include <utility>
#include <vector>

namespace hyfrac
{
  class SolidModel;

  /**
   * The frames of a run: one VTU file per rank and frame (and a PVTU record
   * when there are several ranks) in "<output directory>/frames/", and the
   * PVD time series "<output directory>/solution.pvd" that ParaView opens.
   * Every file is written atomically, the PVD record last, so the series
   * always lists complete frames only.
   *
   * Point data: displacement and velocity; cell data: Cauchy stress
   * (symmetric tensor), pressure (-tr(sigma)/3, positive in compression),
   * von Mises stress, stress work density, body and element number; for
   * plastic materials also equivalent plastic strain and temperature.
   */
  class FrameOutput
  {
  public:
    FrameOutput(const std::string &directory, const MPI_Comm communicator);

    /// Writes the frame at @p time; @p velocity holds the nodal velocities
    /// at that time, ghost entries included.
    void
    write(const SolidModel                                         &solid,
          const dealii::LinearAlgebra::distributed::Vector<double> &velocity,
          const double                                              time);

    unsigned int
    n_frames() const
    {
      return records.size();
    }

  private:
    std::string                                 directory;
    MPI_Comm                                    communicator;
    std::vector<std::pair<double, std::string>> records;
  };
} // namespace hyfrac

#endif
