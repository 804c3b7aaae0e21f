#ifndef hyfrac_output_summary_ranges_h
#define hyfrac_output_summary_ranges_h

#include <string>
#include <vector>

namespace hyfrac
{
  class ParameterFile;
  class Statistics;

  /**
   * The test summary of a scene whose exact numbers are not reproducible
   * (a fracture run, where rounding decides which element breaks first):
   * each statistics column named gets one line saying whether its last
   * value lies in its range, "name: in [low, high]", or else
   * "name = value: outside [low, high]", which makes the comparison with
   * the expected output fail and shows the value.
   *
   * Written as "name: low..high; name: low..high" (Output/Summary ranges).
   */
  class SummaryRanges
  {
  public:
    /// Reads @p text; errors name the entry of @p file.
    void
    parse(const std::string &text, const ParameterFile &file);

    bool
    empty() const
    {
      return ranges.empty();
    }

    /// Checks that every name is a column of @p stats (after its first
    /// row), else an error that names the entry and the columns there are.
    void
    check_columns(const Statistics &stats, const ParameterFile &file) const;

    /// The summary lines of the last row of @p stats.
    std::string
    report(const Statistics &stats) const;

  private:
    struct Range
    {
      std::string name;
      double      low, high;
    };
    std::vector<Range> ranges;
  };
} // namespace hyfrac

#endif
