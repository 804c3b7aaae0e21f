#ifndef hyfrac_output_scene_fingerprint_h
#define hyfrac_output_scene_fingerprint_h

#include <deal.II/base/parameter_handler.h>
#include <string>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;

  /**
   * What shapes a run's state, as lines "Section/Entry = value": every
   * parameter of the scene except those a resumed run may change
   * (changeable_on_resume(): end time, step limit, threads, guards, output
   * and checkpoint settings), and, for each body meshed from a file, a
   * checksum of the file's contents. Every checkpoint holds it; a resume
   * compares it with the scene's and refuses a checkpoint of another scene,
   * naming the first line that differs.
   */
  class SceneFingerprint
  {
  public:
    SceneFingerprint() = default;

    /// From the scene's parameters and the files its bodies are meshed
    /// from (a file that cannot be read counts as empty).
    SceneFingerprint(const dealii::ParameterHandler &prm,
                     const std::vector<std::string> &mesh_files);

    /// The parameters, as "Section/Entry", that may differ on resume.
    static const std::vector<std::string> &
    changeable_on_resume();

    void
    save(CheckpointWriter &out) const;

    /// Reads the fingerprint of a checkpoint; throws InputError naming
    /// @p checkpoint and the first line in which it differs from this one
    /// (or that it has none: written by an older hyfrac).
    void
    check(CheckpointReader &in, const std::string &checkpoint) const;

    const std::vector<std::string> &
    lines() const
    {
      return entries;
    }

  private:
    std::vector<std::string> entries; ///< sorted
  };
} // namespace hyfrac

#endif
