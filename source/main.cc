// hyfrac: the command-line program.
//
//   hyfrac scene.prm             run a scene
//   hyfrac --print-parameters    every parameter, its documentation, default
//
// Bad input and failed runs end with one line on stderr naming the file,
// parameter or element, and a non-zero exit status: 1 for bad input, 2 for a
// run that failed, 3 for anything else.

#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/simulator/simulator.h>
#include <iostream>
#include <sstream>

namespace
{
  void
  print_usage(std::ostream &out)
  {
    out << "usage: hyfrac <scene.prm>\n"
           "       hyfrac --print-parameters\n"
           "       hyfrac --help\n";
  }
} // namespace

int
main(int argc, char **argv)
{
  using namespace dealii;
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv);
  const bool root = Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  // deal.II's own error messages would print a stack trace to the terminal
  // for every failed check; hyfrac reports errors itself, in one line.
  deal_II_exceptions::disable_abort_on_exception();
  deal_II_exceptions::suppress_stacktrace_in_exceptions();

  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() != 1)
  {
    if (root)
      print_usage(std::cerr);
    return 1;
  }
  if (args[0] == "--help" || args[0] == "-h")
  {
    if (root)
      print_usage(std::cout);
    return 0;
  }
  if (args[0] == "--print-parameters")
  {
    if (root)
      hyfrac::Simulator::print_parameters(std::cout);
    return 0;
  }

  try
  {
    hyfrac::Simulator simulator(args[0]);
    simulator.run();
    if (simulator.stopped_by_signal() != 0)
      return 128 + simulator.stopped_by_signal();
  }
  catch (const hyfrac::InputError &e)
  {
    if (root)
      std::cerr << "hyfrac: error: " << e.what() << std::endl;
    return 1;
  }
  catch (const hyfrac::RunError &e)
  {
    // Every rank stops; the one that saw the failure says what it was.
    if (std::string(e.what()).size() > 0)
      std::cerr << "hyfrac: run failed: " << e.what() << std::endl;
    return 2;
  }
  catch (const dealii::ExceptionBase &e)
  {
    std::ostringstream info;
    e.print_info(info);
    std::cerr << "hyfrac: error: " << hyfrac::one_line(info.str()) << std::endl;
    return 3;
  }
  catch (const std::exception &e)
  {
    std::cerr << "hyfrac: error: " << e.what() << std::endl;
    return 3;
  }
  return 0;
}
