// catrib: parses RIB (ASCII, binary or gzipped; files or standard input) and
// writes it back as canonical RIB, like the RenderMan utility of the same
// name. Exits non-zero with the first error's file:line:col.
#include <memory>
#include <string>
#include <vector>

#include "renderer/ri/parser.h"
#include "renderer/ri/writer.h"
#include "tools/common/toolmain.h"

int main(int argc, char** argv) {
  shl::Tool tool("catrib", "Parse RIB files and write them as canonical RIB");
  std::vector<std::string> inputs;
  std::string output = "-";
  bool binary = false, gzip = false, expand = false, noComments = false;
  shl::ri::FrontendOptions fo;
  auto& app = tool.app();
  app.add_option("inputs", inputs,
                 "RIB files (ASCII, binary or gzip); '-' or none reads standard input (a pipe, /dev/stdin)");
  app.add_option("-o,--output", output, "output file ('-' = stdout)");
  app.add_flag("--binary", binary, "write binary RIB");
  app.add_flag("--gzip", gzip, "gzip the output");
  app.add_flag("--expand-archives", expand, "replace ReadArchive and inline archives by their contents");
  app.add_option("--max-expanded", fo.maxExpandedValues,
                 "with --expand-archives: stop when archives deliver more than this many requests plus values "
                 "(archives that read others several times multiply)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--strip-comments", noComments, "drop # and ## comments");
  return tool.Run(argc, argv, [&] {
    if (inputs.empty()) inputs.push_back("-");
    shl::ri::WriterOptions wo;
    wo.binary = binary;
    wo.gzip = gzip;
    auto writer = shl::Require(shl::ri::RibWriter::Open(output, wo));
    fo.expandArchives = expand;
    fo.keepComments = !noComments;
    shl::ri::Frontend frontend(*writer, fo);
    for (const std::string& in : inputs) {
      frontend.ParseFile(in, shl::SourceLocation{});
      if (frontend.Aborted()) break;
    }
    frontend.Finish();
    // Do not leave output behind for input with errors.
    if (!frontend.Result().ok())
      throw shl::ToolError(std::to_string(frontend.ErrorCount()) + " error(s), the first: " +
                           frontend.Result().message());
    shl::Require(writer->Close());
    return 0;
  });
}
