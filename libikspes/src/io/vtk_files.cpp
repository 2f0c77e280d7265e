#include "ikspes/io/vtk_files.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataCompressor.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "ikspes/atomic_file.hpp"
#include "ikspes/derived.hpp"
#include "ikspes/error.hpp"

namespace ikspes::io {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// VTK messages

// Collects the error messages VTK objects raise, so that a failure becomes one InputError that
// names the file instead of VTK's text on stderr. An object with an ErrorEvent observer hands
// its messages to the observer and prints nothing.
class MessageCollector : public vtkCommand {
 public:
  static MessageCollector* New() { return new MessageCollector; }

  void watch(vtkObject* object) {
    if (object != nullptr) object->AddObserver(vtkCommand::ErrorEvent, this);
  }

  void Execute(vtkObject* caller, unsigned long /*event*/, void* data) override {
    std::string text = data != nullptr ? static_cast<const char*>(data) : "";
    // VTK's text is "ERROR: In <source file>, line <n>\n<Class> (0x55d0...): <message>"; the
    // source line and the address mean nothing to a user.
    if (text.rfind("ERROR: In ", 0) == 0 || text.rfind("Warning: In ", 0) == 0)
      text.erase(0, std::min(text.size(), text.find('\n') + 1));
    if (const auto p = text.find("): "); p != std::string::npos && p < 100) text.erase(0, p + 3);
    // The executive only adds "returned failure for request" and a dump of its request, after
    // the reader has said what went wrong.
    const bool executive = vtkExecutive::SafeDownCast(caller) != nullptr;
    if (executive) text = text.substr(0, text.find(" for request"));
    std::replace(text.begin(), text.end(), '\n', ' ');
    while (!text.empty() && text.back() == ' ') text.pop_back();
    if (text.empty()) text = "unknown VTK error";
    auto& list = executive ? secondary_ : primary_;
    if (std::find(list.begin(), list.end(), text) == list.end()) list.push_back(std::move(text));
  }

  bool empty() const { return primary_.empty() && secondary_.empty(); }
  std::string text() const {
    const auto& list = primary_.empty() ? secondary_ : primary_;
    std::string all;
    for (const auto& m : list) all += (all.empty() ? "" : "; ") + m;
    return all.empty() ? std::string("unknown VTK error") : all;
  }

 private:
  std::vector<std::string> primary_;
  std::vector<std::string> secondary_;
};

// ---------------------------------------------------------------------------------------------
// How registry fields map to VTK arrays

// Written component names. Stored component c is written component c for every shape (the
// extra written components are zero), so the stored tensor order xx yy zz xy is ParaView's
// XX YY ZZ XY and only YZ, XZ are added.
constexpr std::array<const char*, 3> kVectorNames = {"X", "Y", "Z"};
constexpr std::array<const char*, 6> kTensorNames = {"XX", "YY", "ZZ", "XY", "YZ", "XZ"};
static_assert(kXX == 0 && kYY == 1 && kZZ == 2 && kXY == 3,
              "stored tensor components must match the first four ParaView components");

int vtk_type(ValueType t) {
  switch (t) {
    case ValueType::Float64:
      return VTK_DOUBLE;
    case ValueType::Int32:
      return VTK_INT;
    case ValueType::UInt8:
      return VTK_UNSIGNED_CHAR;
  }
  throw std::logic_error("unknown ValueType");
}

std::string type_name(ValueType t) {
  switch (t) {
    case ValueType::Float64:
      return "double";
    case ValueType::Int32:
      return "int32";
    case ValueType::UInt8:
      return "uint8";
  }
  throw std::logic_error("unknown ValueType");
}

// The name of a VTK array type in the same words as type_name().
std::string vtk_type_name(int t) {
  switch (t) {
    case VTK_DOUBLE:
      return "double";
    case VTK_FLOAT:
      return "float";
    case VTK_INT:
      return "int32";
    case VTK_UNSIGNED_INT:
      return "uint32";
    case VTK_SHORT:
      return "int16";
    case VTK_UNSIGNED_SHORT:
      return "uint16";
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
      return "int8";
    case VTK_UNSIGNED_CHAR:
      return "uint8";
    case VTK_LONG:
    case VTK_LONG_LONG:
    case VTK_ID_TYPE:
      return "int64";
    case VTK_UNSIGNED_LONG:
    case VTK_UNSIGNED_LONG_LONG:
      return "uint64";
    case VTK_STRING:
      return "string";
    case VTK_BIT:
      return "bit";
    default:
      return "VTK type " + std::to_string(t);
  }
}

void name_components(vtkAbstractArray* a, Shape shape) {
  if (shape == Shape::Vector)
    for (int c = 0; c < 3; ++c) a->SetComponentName(c, kVectorNames[static_cast<std::size_t>(c)]);
  if (shape == Shape::SymTensor)
    for (int c = 0; c < 6; ++c) a->SetComponentName(c, kTensorNames[static_cast<std::size_t>(c)]);
}

// Copies a field into a new VTK array with the written component count; components the data
// model does not store (vector z, tensor YZ and XZ) are zero.
vtkSmartPointer<vtkAbstractArray> to_vtk_array(const Particles& p, const FieldInfo& f) {
  const auto n = static_cast<vtkIdType>(p.size());
  const int stored = stored_components(f.shape);
  const int written = written_components(f.shape);
  vtkSmartPointer<vtkAbstractArray> result;
  switch (f.type) {
    case ValueType::Float64: {
      auto a = vtkSmartPointer<vtkDoubleArray>::New();
      a->SetNumberOfComponents(written);
      a->SetNumberOfTuples(n);
      double* out = a->GetPointer(0);
      std::fill(out, out + n * written, 0.0);
      for (int c = 0; c < stored; ++c) {
        const auto src = p.real(f.id, c);
        for (vtkIdType i = 0; i < n; ++i) out[i * written + c] = src[static_cast<std::size_t>(i)];
      }
      result = a;
      break;
    }
    case ValueType::Int32: {
      // The data model stores integer fields as scalars only (Particles::int32 has no component).
      if (f.shape != Shape::Scalar) throw std::logic_error("non-scalar int32 field");
      auto a = vtkSmartPointer<vtkIntArray>::New();
      a->SetNumberOfTuples(n);
      std::copy_n(p.int32(f.id).data(), n, a->GetPointer(0));
      result = a;
      break;
    }
    case ValueType::UInt8: {
      if (f.shape != Shape::Scalar) throw std::logic_error("non-scalar uint8 field");
      auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
      a->SetNumberOfTuples(n);
      std::copy_n(p.uint8(f.id).data(), n, a->GetPointer(0));
      result = a;
      break;
    }
  }
  result->SetName(std::string(f.name).c_str());
  name_components(result, f.shape);
  return result;
}

// Fields that are point data: written ones, except the position, which is the points.
bool is_point_array(const FieldInfo& f) {
  return f.output && f.id != Field::Position;
}

// ---------------------------------------------------------------------------------------------
// Writing and reading XML files

// Appended raw binary, zlib, 64-bit headers and ids: compact, fast, and fine for > 4 GiB.
template <class Writer>
void write_xml(const fs::path& file, vtkDataObject* data) {
  write_atomically(file, [&](const fs::path& tmp) {
    auto writer = vtkSmartPointer<Writer>::New();
    auto messages = vtkSmartPointer<MessageCollector>::New();
    messages->watch(writer);
    messages->watch(writer->GetExecutive());
    writer->SetInputData(data);
    writer->SetFileName(tmp.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();
    writer->SetIdTypeToInt64();
    messages->watch(writer->GetCompressor());
    const int ok = writer->Write();
    if (ok == 0 || !messages->empty() || writer->GetErrorCode() != 0) {
      // VTK names the temporary file; the user knows the target.
      std::string why = messages->text();
      for (auto p = why.find(tmp.string()); p != std::string::npos; p = why.find(tmp.string()))
        why.replace(p, tmp.string().size(), file.string());
      throw InputError(file.string() + ": cannot write: " + why);
    }
  });
}

// VTK is not exception safe: it sizes its buffers from the counts in a file, and a count far
// beyond what the file can hold (a corrupt or hostile file) makes it throw bad_alloc or
// length_error from deep inside a read, leaking what it had allocated (found by fuzzing,
// docs/FUZZING.md). So the counts are checked against the file size first: a value needs at
// least one byte in ASCII and zlib compresses at most 1032:1. Returns what is wrong, or "".
std::string implausible_sizes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.find("</VTKFile>") == std::string::npos)
    return "no </VTKFile> at the end: the file is truncated, or not a VTK XML file";
  const double limit = 1100.0 * static_cast<double>(text.size()) + 4096.0;
  const auto appended = text.find("<AppendedData");
  const std::string_view head(text.data(), appended == std::string::npos ? text.size() : appended);
  // The value of every attr="..." in the XML part, as a number (NaN if it is none).
  const auto values = [&](std::string_view attr) {
    std::vector<std::pair<std::string, double>> out;
    const std::string key = std::string(attr) + "=\"";
    for (std::size_t p = head.find(key); p != std::string_view::npos; p = head.find(key, p + 1)) {
      if (p > 0 && std::isalnum(static_cast<unsigned char>(head[p - 1]))) continue;
      const std::size_t a = p + key.size(), b = head.find('"', a);
      if (b == std::string_view::npos) break;
      const std::string v(head.substr(a, std::min<std::size_t>(b - a, 40)));
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      out.emplace_back(v, end != v.c_str() ? d : std::nan(""));
    }
    return out;
  };
  for (const char* attr : {"NumberOfPoints", "NumberOfCells", "NumberOfTuples", "NumberOfLines",
                           "NumberOfVerts", "NumberOfPolys", "NumberOfStrips"})
    for (const auto& [v, d] : values(attr))
      if (d > limit) return std::string(attr) + "=\"" + v + "\" is more than the file can hold";
  // Cells counted in a piece without their element make VTK 9.1 dereference a null pointer
  // (found by fuzzing); geometry files hold lines only anyway.
  for (const auto& [attr, element] :
       {std::pair{"NumberOfPoints", "<Points"}, std::pair{"NumberOfCells", "<Cells"},
        std::pair{"NumberOfLines", "<Lines"}, std::pair{"NumberOfVerts", "<Verts"},
        std::pair{"NumberOfPolys", "<Polys"}, std::pair{"NumberOfStrips", "<Strips"}})
    for (const auto& [v, d] : values(attr))
      if (d != 0 && head.find(element) == std::string_view::npos)
        return std::string(attr) + "=\"" + v + "\" but no " + element + "> element";
  // So does an array without a type attribute (found by fuzzing).
  for (const char* element : {"<DataArray", "<Array"})
    for (std::size_t p = head.find(element); p != std::string_view::npos;
         p = head.find(element, p + 1)) {
      const std::string_view tag = head.substr(p, head.find('>', p) - p);
      const auto t = tag.find(" type=\"");
      if (t == std::string_view::npos)
        return std::string("an ") + (element + 1) + " element at byte " + std::to_string(p) +
               " has no type attribute";
      // An unknown type makes VTK 9.1 dereference a null pointer too.
      const std::string_view type = tag.substr(t + 7, tag.find('"', t + 7) - (t + 7));
      static constexpr std::array<std::string_view, 12> kTypes = {
          "Int8",   "Int16",  "Int32",   "Int64",   "UInt8",  "UInt16",
          "UInt32", "UInt64", "Float32", "Float64", "String", "Bit"};
      if (std::find(kTypes.begin(), kTypes.end(), type) == kTypes.end())
        return std::string("an ") + (element + 1) + " element at byte " + std::to_string(p) +
               " has the unknown type \"" + std::string(type.substr(0, 40)) + "\"";
    }
  // 0 components makes VTK 9.1 dereference a null pointer (found by fuzzing).
  for (const auto& [v, d] : values("NumberOfComponents"))
    if (!(d >= 1 && d <= 1024)) return "NumberOfComponents=\"" + v + "\" is not in 1 to 1024";
  // Points with other than 3 components make vtkPoints fail outside the reader (its message on
  // stderr, and a leak).
  if (const auto p = head.find("<Points>"); p != std::string_view::npos) {
    const auto a = head.find("<DataArray", p);
    const std::string_view tag =
        a == std::string_view::npos ? std::string_view() : head.substr(a, head.find('>', a) - a);
    if (a != std::string_view::npos &&
        tag.find(" NumberOfComponents=\"3\"") == std::string_view::npos)
      return "the Points array does not have NumberOfComponents=\"3\"";
  }

  // An ascii array with fewer values than its tuples need makes VTK 9.1's reader crash
  // (vtkXMLDataReader::ReadPieceData, found by fuzzing): count them. Tuples: the piece's points
  // for Points and PointData, its cells (NumberOfCells, or verts + lines + strips + polys) for
  // CellData. Our files hold one piece; only the first piece's counts are checked.
  {
    const auto num_text = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.12g", v);
      return std::string(b);
    };
    const auto first = [&](const char* attr) {
      const auto v = values(attr);
      return v.empty() || !(v.front().second >= 0) ? 0.0 : v.front().second;
    };
    const double points = first("NumberOfPoints");
    const double cells = head.find("NumberOfCells=\"") != std::string_view::npos
                             ? first("NumberOfCells")
                             : first("NumberOfVerts") + first("NumberOfLines") +
                                   first("NumberOfStrips") + first("NumberOfPolys");
    for (const auto& [open, close, tuples] : {std::tuple{"<Points>", "</Points>", points},
                                              std::tuple{"<PointData", "</PointData>", points},
                                              std::tuple{"<CellData", "</CellData>", cells}}) {
      const auto a = head.find(open);
      if (a == std::string_view::npos) continue;
      const auto b = std::min(head.find(close, a), head.find("</Piece>", a));
      for (std::size_t p = head.find("<DataArray", a); p < b; p = head.find("<DataArray", p + 1)) {
        const auto gt = head.find('>', p);
        if (gt == std::string_view::npos || gt > b) break;
        const std::string_view tag = head.substr(p, gt - p);
        if (tag.find("format=\"ascii\"") == std::string_view::npos) continue;
        const auto end = head.find("</DataArray>", gt);
        if (end == std::string_view::npos)
          return "an ascii DataArray at byte " + std::to_string(p) + " is not closed";
        double comps = 1;
        if (const auto c = tag.find("NumberOfComponents=\""); c != std::string_view::npos)
          comps = std::strtod(std::string(tag.substr(c + 20, 12)).c_str(), nullptr);
        // Every value must be a number: VTK 9.1 stops at the first that is not and then reads
        // past what it parsed (a crash in ReadPieceData, found by fuzzing: a value "'0").
        std::size_t count = 0;
        const std::string_view body = head.substr(gt + 1, end - gt - 1);
        for (std::size_t q = 0; q < body.size();) {
          while (q < body.size() && std::isspace(static_cast<unsigned char>(body[q])) != 0) ++q;
          std::size_t r = q;
          while (r < body.size() && std::isspace(static_cast<unsigned char>(body[r])) == 0) ++r;
          if (r == q) break;
          const std::string token(body.substr(q, std::min<std::size_t>(r - q, 64)));
          char* stop = nullptr;
          (void)std::strtod(token.c_str(), &stop);
          if (r - q > 64 || stop != token.c_str() + token.size())
            return "an ascii DataArray at byte " + std::to_string(p) +
                   " holds a value that is not a number: \"" + token.substr(0, 20) + "\"";
          ++count;
          q = r;
        }
        if (static_cast<double>(count) < comps * tuples) {
          std::string name = "at byte " + std::to_string(p);
          if (const auto q = tag.find(" Name=\""); q != std::string_view::npos)
            name = "\"" +
                   std::string(tag.substr(
                       q + 7, std::min<std::size_t>(tag.find('"', q + 7) - (q + 7), 40))) +
                   "\"";
          const std::string section = std::string(open) == "<CellData"  ? "cell data"
                                      : std::string(open) == "<Points>" ? "points"
                                                                        : "point data";
          return "the ascii " + section + " array " + name + " holds " + std::to_string(count) +
                 " values, fewer than " + num_text(comps) + " components x " + num_text(tuples) +
                 (section == "cell data" ? " cells" : " points");
        }
      }
    }
  }

  // Compressed appended data: each array starts with a header [blocks, block size, last block
  // size, compressed size of each block] of header_type integers.
  // The checks below read raw appended data (what our writers write); base64-encoded appended
  // data (VTK's default) is left to VTK.
  if (appended == std::string::npos ||
      !std::string_view(text).substr(appended).starts_with("<AppendedData encoding=\"raw\""))
    return "";
  const bool zlib = head.find("compressor=\"") != std::string_view::npos;
  const std::size_t start = text.find('_', appended);
  if (start == std::string::npos) return "";
  const bool wide = head.find("header_type=\"UInt64\"") != std::string_view::npos;
  const std::size_t word = wide ? 8 : 4;
  const auto read_word = [&](std::size_t at) -> std::optional<double> {
    if (at + word > text.size()) return std::nullopt;
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < word; ++k)  // little endian (the writer's byte order)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(text[at + k])) << (8 * k);
    return static_cast<double>(v);
  };
  // VTK 9.1 writes past the end of a String array whose data holds more strings than its
  // NumberOfTuples (heap overflow, found by fuzzing): count them (zlib blocks, NUL-terminated).
  for (std::size_t p = head.find("<Array"); p != std::string_view::npos;
       p = head.find("<Array", p + 1)) {
    const std::string_view tag = head.substr(p, head.find('>', p) - p);
    const auto attr = [&](std::string_view name) -> std::string {
      const std::string key = " " + std::string(name) + "=\"";
      const auto a = tag.find(key);
      if (a == std::string_view::npos) return "";
      const auto b = tag.find('"', a + key.size());
      return std::string(tag.substr(a + key.size(), b - a - key.size()));
    };
    if (attr("type") != "String" || attr("format") != "appended") continue;
    const double tuples = std::strtod(attr("NumberOfTuples").c_str(), nullptr);
    const double offset = std::strtod(attr("offset").c_str(), nullptr);
    if (!(offset >= 0) || offset > static_cast<double>(text.size())) continue;  // checked below
    const std::size_t at = start + 1 + static_cast<std::size_t>(offset);
    if (!zlib) {  // one word of byte count, then the NUL-terminated strings
      const auto bytes = read_word(at);
      if (!bytes || *bytes > static_cast<double>(text.size() - std::min(text.size(), at + word)))
        return "the String array '" + attr("Name") + "' runs past the end of the file";
      const auto* b = text.data() + at + word;
      const auto n = static_cast<double>(std::count(b, b + static_cast<std::size_t>(*bytes), 0));
      if (n > tuples)
        return "the String array '" + attr("Name") + "' holds " + std::to_string(std::llround(n)) +
               " strings for NumberOfTuples=\"" + attr("NumberOfTuples") + "\"";
      continue;
    }
    const auto blocks = read_word(at), block = read_word(at + word),
               last = read_word(at + 2 * word);
    if (!blocks || !block || !last ||
        *blocks * static_cast<double>(word) >
            static_cast<double>(text.size() - std::min(text.size(), at)))
      continue;  // reported below
    std::size_t strings = 0;
    std::size_t src = at + (3 + static_cast<std::size_t>(*blocks)) * word;
    for (std::size_t b = 0; b < static_cast<std::size_t>(*blocks); ++b) {
      // Compared as doubles first: a word may exceed what a size_t conversion allows.
      const double csize_d = read_word(at + (3 + b) * word).value_or(0.0);
      const double out_d = static_cast<double>(b + 1) == *blocks && *last > 0 ? *last : *block;
      if (csize_d > static_cast<double>(text.size() - std::min(text.size(), src)) ||
          out_d > static_cast<double>(1u << 26))
        break;  // reported below
      const auto csize = static_cast<std::size_t>(csize_d);
      auto out_size = static_cast<uLongf>(out_d);
      std::vector<Bytef> out(out_size);
      if (uncompress(out.data(), &out_size, reinterpret_cast<const Bytef*>(text.data() + src),
                     static_cast<uLong>(csize)) != Z_OK)
        return "the String array '" + attr("Name") + "' does not decompress";
      strings += static_cast<std::size_t>(std::count(out.begin(), out.begin() + out_size, 0));
      src += csize;
    }
    if (static_cast<double>(strings) > tuples)
      return "the String array '" + attr("Name") + "' holds " + std::to_string(strings) +
             " strings for NumberOfTuples=\"" + attr("NumberOfTuples") + "\"";
  }
  if (!zlib) return "";
  for (const auto& [v, offset] : values("offset")) {
    if (!(offset >= 0) || offset > static_cast<double>(text.size()))
      return "offset=\"" + v + "\" is past the end of the file";
    const std::size_t at = start + 1 + static_cast<std::size_t>(offset);
    const auto blocks = read_word(at), block = read_word(at + word),
               last = read_word(at + 2 * word);
    if (!blocks || !block || !last)
      return "the compressed block header at offset " + v + " is cut off";
    const double room = static_cast<double>(text.size() - std::min(text.size(), at));
    if (*blocks * static_cast<double>(word) > room || *last > *block || *blocks * *block > limit ||
        *block > limit)
      return "the compressed block header at offset " + v + " is corrupt";
    double compressed = 0.0;
    for (std::size_t b = 0; b < static_cast<std::size_t>(*blocks); ++b)
      compressed += read_word(at + (3 + b) * word).value_or(0.0);
    if (compressed > room) return "the compressed blocks at offset " + v + " run past the end";
  }
  return "";
}

// Runs a VTK XML reader on file; a missing, unreadable or corrupt file is an InputError.
template <class Reader>
void read_xml(Reader* reader, const fs::path& file, const std::string& what) {
  const std::string prefix = file.string() + ": not a readable " + what + ": ";
  std::error_code ec;
  const auto status = fs::status(file, ec);
  // Checked here because VTK's message for these cases ("Error opening file") says less.
  if (!fs::exists(status)) throw InputError(prefix + "no such file");
  if (fs::is_directory(status)) throw InputError(prefix + "is a directory");
  if (fs::is_regular_file(status) && fs::file_size(file, ec) == 0)
    throw InputError(prefix + "the file is empty");
  if (fs::is_regular_file(status))
    if (const std::string bad = implausible_sizes(file); !bad.empty())
      throw InputError(prefix + "corrupt data (" + bad + ")");
  auto messages = vtkSmartPointer<MessageCollector>::New();
  messages->watch(reader);
  messages->watch(reader->GetExecutive());
  reader->SetParserErrorObserver(messages);
  reader->SetFileName(file.c_str());
  try {
    // The header first: it makes the decompressor, whose errors would otherwise reach stderr.
    reader->UpdateInformation();
    if (messages->empty() && reader->GetXMLParser() != nullptr)
      messages->watch(reader->GetXMLParser()->GetCompressor());
    if (messages->empty()) reader->Update();
  } catch (const std::exception& e) {
    // Corrupt compression headers make VTK size its buffers from garbage.
    throw InputError(prefix + "corrupt data (" + e.what() + ")");
  }
  if (!messages->empty() || reader->GetErrorCode() != 0 ||
      reader->GetOutputDataObject(0) == nullptr)
    throw InputError(prefix + messages->text());
}

bool finite(const double* x) {
  return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

// A 1-component numeric cell array with one value per cell, as integers.
std::optional<std::vector<long long>> integer_cell_array(const std::string& file, vtkCellData* cd,
                                                         const char* name, vtkIdType cells) {
  vtkAbstractArray* abstract = cd->GetAbstractArray(name);
  if (abstract == nullptr) return std::nullopt;
  auto* a = vtkDataArray::SafeDownCast(abstract);
  const std::string where = file + ": cell array '" + name + "'";
  if (a == nullptr)
    throw InputError(where + " has type " + vtk_type_name(abstract->GetDataType()) +
                     ", expected int32");
  if (a->GetNumberOfComponents() != 1)
    throw InputError(where + " has " + std::to_string(a->GetNumberOfComponents()) +
                     " components, expected 1");
  if (a->GetNumberOfTuples() != cells)
    throw InputError(where + " has " + std::to_string(a->GetNumberOfTuples()) +
                     " tuples, expected " + std::to_string(cells) + " (one per cell)");
  std::vector<long long> values(static_cast<std::size_t>(cells));
  for (vtkIdType c = 0; c < cells; ++c) {
    const double v = a->GetComponent(c, 0);
    if (!(std::abs(v) < 1e15) || v != std::floor(v))
      throw InputError(where + ": cell " + std::to_string(c) + " holds " + std::to_string(v) +
                       ", expected an integer");
    values[static_cast<std::size_t>(c)] = static_cast<long long>(v);
  }
  return values;
}

// Distinct vertices of a ring (an outline with too few is degenerate).
std::size_t distinct_vertices(std::vector<Vec2> v) {
  std::sort(v.begin(), v.end(),
            [](const Vec2& a, const Vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  return static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
}

constexpr int kKindOutline = 0;
constexpr int kKindFissure = 1;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Particles

void write_particles_vtu(const fs::path& file, const Particles& particles,
                         const VtuOptions& options) {
  const auto n = static_cast<vtkIdType>(particles.size());
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();

  auto coords = vtkSmartPointer<vtkDoubleArray>::New();
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(n);
  const auto x = particles.real(Field::Position, 0);
  const auto y = particles.real(Field::Position, 1);
  double* xyz = coords->GetPointer(0);
  for (vtkIdType i = 0; i < n; ++i) {
    xyz[3 * i] = x[static_cast<std::size_t>(i)];
    xyz[3 * i + 1] = y[static_cast<std::size_t>(i)];
    xyz[3 * i + 2] = 0.0;
  }
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetData(coords);
  grid->SetPoints(points);

  // One vertex per particle, so that ParaView shows points without a Glyph filter.
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfTuples(n + 1);
  connectivity->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i <= n; ++i) offsets->SetValue(i, i);
  for (vtkIdType i = 0; i < n; ++i) connectivity->SetValue(i, i);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, connectivity);
  grid->SetCells(VTK_VERTEX, cells);

  for (const FieldInfo& f : field_registry()) {
    if (!is_point_array(f)) continue;
    if (!options.fields.empty() &&
        std::find(options.fields.begin(), options.fields.end(), f.id) == options.fields.end())
      continue;
    grid->GetPointData()->AddArray(to_vtk_array(particles, f));
  }

  auto state_names = vtkSmartPointer<vtkStringArray>::New();
  state_names->SetName("state_names");
  for (const auto s : kStateNames) state_names->InsertNextValue(std::string(s));
  grid->GetFieldData()->AddArray(state_names);
  if (options.time) {
    // ParaView reads the "TimeValue" field array as the time of a frame.
    auto time = vtkSmartPointer<vtkDoubleArray>::New();
    time->SetName("TimeValue");
    time->InsertNextValue(*options.time);
    grid->GetFieldData()->AddArray(time);
  }

  write_xml<vtkXMLUnstructuredGridWriter>(file, grid);
}

Particles read_particles_vtu(const fs::path& file) {
  const std::string name = file.string();
  auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  read_xml(reader.Get(), file, "VTK unstructured grid");
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (grid == nullptr) throw InputError(name + ": not a readable VTK unstructured grid");

  const vtkIdType n = grid->GetNumberOfPoints();
  Particles p(static_cast<std::size_t>(n));

  if (n > 0) {
    vtkPoints* points = grid->GetPoints();
    if (points == nullptr) throw InputError(name + ": has no points");
    auto x = p.real(Field::Position, 0);
    auto y = p.real(Field::Position, 1);
    double xyz[3];
    for (vtkIdType i = 0; i < n; ++i) {
      points->GetPoint(i, xyz);
      if (!finite(xyz))
        throw InputError(name + ": point " + std::to_string(i) + " has a non-finite position");
      x[static_cast<std::size_t>(i)] = xyz[0];
      y[static_cast<std::size_t>(i)] = xyz[1];
    }
  }

  vtkPointData* pd = grid->GetPointData();
  for (const FieldInfo& f : field_registry()) {
    // Derived fields are not state: recomputed below, so files from elsewhere need not hold them.
    if (!is_point_array(f) || f.derived) continue;
    const std::string array = std::string(f.name);
    const std::string where = name + ": array '" + array + "'";
    vtkAbstractArray* a = pd->GetAbstractArray(array.c_str());
    if (a == nullptr) throw InputError(name + ": missing point array '" + array + "'");
    if (a->GetDataType() != vtk_type(f.type))
      throw InputError(where + " has type " + vtk_type_name(a->GetDataType()) + ", expected " +
                       type_name(f.type));
    const int written = written_components(f.shape);
    if (a->GetNumberOfComponents() != written)
      throw InputError(where + " has " + std::to_string(a->GetNumberOfComponents()) +
                       " components, expected " + std::to_string(written));
    if (a->GetNumberOfTuples() != n)
      throw InputError(where + " has " + std::to_string(a->GetNumberOfTuples()) +
                       " tuples, expected " + std::to_string(n) + " (one per point)");
    // The XML reader makes plain (array-of-structs) arrays of the file's type.
    switch (f.type) {
      case ValueType::Float64: {
        auto* d = vtkArrayDownCast<vtkDoubleArray>(a);
        if (d == nullptr) throw InputError(where + " is not a plain double array");
        const double* src = d->GetPointer(0);
        // NaN or infinity in a state array would spread through the whole run.
        for (int c = 0; c < stored_components(f.shape); ++c) {
          auto dst = p.real(f.id, c);
          for (vtkIdType i = 0; i < n; ++i) {
            const double v = src[i * written + c];
            if (!std::isfinite(v)) {
              std::ostringstream o;
              o << where;
              if (written > 1) o << " component " << c;
              o << " holds " << v << " at point " << i << ": values must be finite";
              throw InputError(o.str());
            }
            dst[static_cast<std::size_t>(i)] = v;
          }
        }
        break;
      }
      case ValueType::Int32: {
        auto* d = vtkArrayDownCast<vtkIntArray>(a);
        if (d == nullptr) throw InputError(where + " is not a plain int32 array");
        std::copy_n(d->GetPointer(0), n, p.int32(f.id).data());
        break;
      }
      case ValueType::UInt8: {
        auto* d = vtkArrayDownCast<vtkUnsignedCharArray>(a);
        if (d == nullptr) throw InputError(where + " is not a plain uint8 array");
        std::copy_n(d->GetPointer(0), n, p.uint8(f.id).data());
        break;
      }
    }
  }

  compute_derived(p);

  // A state outside the enum would be undefined behaviour wherever it is switched on.
  const auto states = p.uint8(Field::State);
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i] >= kStateCount)
      throw InputError(name + ": array '" + std::string(info(Field::State).name) + "' holds " +
                       std::to_string(states[i]) + " at index " + std::to_string(i) +
                       ", not a particle state (0 to " + std::to_string(kStateCount - 1) + ")");

  const auto modes = p.uint8(Field::FailureMode);
  for (std::size_t i = 0; i < modes.size(); ++i)
    if (modes[i] > static_cast<std::uint8_t>(FailureMode::Shear))
      throw InputError(name + ": array '" + std::string(info(Field::FailureMode).name) +
                       "' holds " + std::to_string(modes[i]) + " at index " + std::to_string(i) +
                       ", not a failure mode (0 none, 1 tensile, 2 shear)");

  // Files that name their states must number them as we do (files from another seeder may not
  // name them at all).
  if (auto* names =
          vtkStringArray::SafeDownCast(grid->GetFieldData()->GetAbstractArray("state_names"))) {
    const vtkIdType count = names->GetNumberOfValues();
    for (vtkIdType k = 0; k < count; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (uk >= kStateCount || names->GetValue(k) != std::string(kStateNames[uk]))
        throw InputError(name + ": field array 'state_names' entry " + std::to_string(k) + " is '" +
                         names->GetValue(k) + "', expected '" +
                         (uk < kStateCount ? std::string(kStateNames[uk]) : std::string()) + "'");
    }
  }
  return p;
}

// ---------------------------------------------------------------------------------------------
// Geometry

void write_geometry_vtp(const fs::path& file, const GeometrySet& geometry) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto kind = vtkSmartPointer<vtkIntArray>::New();
  kind->SetName("kind");
  auto index = vtkSmartPointer<vtkIntArray>::New();
  index->SetName("index");
  auto names = vtkSmartPointer<vtkStringArray>::New();
  names->SetName("tunnel_names");

  std::vector<vtkIdType> ids;
  for (std::size_t t = 0; t < geometry.tunnels.size(); ++t) {
    const Outline& o = geometry.tunnels[t];
    // Refused here so that every file we write can be read back.
    if (distinct_vertices(o.vertices) < 3)
      throw InputError(file.string() + ": tunnel outline " + std::to_string(t) + " ('" + o.name +
                       "') has fewer than 3 distinct vertices");
    ids.clear();
    for (const Vec2& v : o.vertices) ids.push_back(points->InsertNextPoint(v.x, v.y, 0.0));
    ids.push_back(ids.front());  // closed polyline
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    kind->InsertNextValue(kKindOutline);
    index->InsertNextValue(static_cast<int>(t));
    names->InsertNextValue(o.name);
  }
  for (std::size_t s = 0; s < geometry.fissures.size(); ++s) {
    const Segment& seg = geometry.fissures[s];
    const vtkIdType pair[2] = {points->InsertNextPoint(seg.a.x, seg.a.y, 0.0),
                               points->InsertNextPoint(seg.b.x, seg.b.y, 0.0)};
    lines->InsertNextCell(2, pair);
    kind->InsertNextValue(kKindFissure);
    index->InsertNextValue(static_cast<int>(s));
  }

  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->GetCellData()->AddArray(kind);
  poly->GetCellData()->AddArray(index);
  poly->GetFieldData()->AddArray(names);
  write_xml<vtkXMLPolyDataWriter>(file, poly);
}

GeometrySet read_geometry_vtp(const fs::path& file) {
  const std::string name = file.string();
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  read_xml(reader.Get(), file, "VTK polydata file");
  vtkPolyData* poly = reader->GetOutput();
  if (poly == nullptr) throw InputError(name + ": not a readable VTK polydata file");

  if (poly->GetNumberOfVerts() + poly->GetNumberOfPolys() + poly->GetNumberOfStrips() > 0)
    throw InputError(name +
                     ": holds vertex, polygon or strip cells; a geometry file holds "
                     "lines only (closed polylines for outlines, 2-point lines for "
                     "fissures)");
  const vtkIdType ncells = poly->GetNumberOfLines();
  GeometrySet g;
  if (ncells == 0) return g;

  vtkPoints* points = poly->GetPoints();
  if (points == nullptr) throw InputError(name + ": has lines but no points");
  const auto kind = integer_cell_array(name, poly->GetCellData(), "kind", ncells);
  if (!kind) throw InputError(name + ": missing cell array 'kind'");
  const auto index = integer_cell_array(name, poly->GetCellData(), "index", ncells);

  auto point = [&](vtkIdType id, vtkIdType cell) {
    if (id < 0 || id >= points->GetNumberOfPoints())
      throw InputError(name + ": cell " + std::to_string(cell) + " refers to point " +
                       std::to_string(id) + ", which does not exist");
    double xyz[3];
    points->GetPoint(id, xyz);
    if (!finite(xyz))
      throw InputError(name + ": point " + std::to_string(id) + " has a non-finite position");
    return Vec2{xyz[0], xyz[1]};
  };

  // Items in file order with their index within their kind.
  std::vector<std::pair<long long, Outline>> outlines;
  std::vector<std::pair<long long, Segment>> fissures;
  vtkCellArray* lines = poly->GetLines();
  for (vtkIdType c = 0; c < ncells; ++c) {
    vtkIdType npts = 0;
    const vtkIdType* ids = nullptr;
    lines->GetCellAtId(c, npts, ids);
    const std::string cell = name + ": cell " + std::to_string(c);
    const long long k = (*kind)[static_cast<std::size_t>(c)];
    if (k == kKindOutline) {
      Outline o;
      for (vtkIdType j = 0; j < npts; ++j) o.vertices.push_back(point(ids[j], c));
      // Closed: the same point id first and last (a copy of the first point also closes it, as
      // CAD exports often write).
      if (npts < 2 || (ids[0] != ids[npts - 1] && o.vertices.front() != o.vertices.back()))
        throw InputError(cell +
                         " (tunnel outline) is not closed: its last point must be its "
                         "first");
      o.vertices.pop_back();
      if (distinct_vertices(o.vertices) < 3)
        throw InputError(cell + " (tunnel outline) has fewer than 3 distinct vertices");
      outlines.emplace_back(
          index ? (*index)[static_cast<std::size_t>(c)] : static_cast<long long>(outlines.size()),
          std::move(o));
    } else if (k == kKindFissure) {
      if (npts != 2)
        throw InputError(cell + " (fissure) has " + std::to_string(npts) + " points, expected 2");
      fissures.emplace_back(
          index ? (*index)[static_cast<std::size_t>(c)] : static_cast<long long>(fissures.size()),
          Segment{point(ids[0], c), point(ids[1], c)});
    } else {
      throw InputError(cell + " has kind " + std::to_string(k) +
                       ", expected 0 (tunnel outline) or 1 (fissure)");
    }
  }

  // Places items by their 'index', which must number each kind 0, 1, 2, ...
  auto place = [&](auto& items, auto& out, const char* what) {
    using Item = typename std::decay_t<decltype(out)>::value_type;
    std::vector<std::optional<Item>> slots(items.size());
    for (auto& [i, item] : items) {
      if (i < 0 || static_cast<std::size_t>(i) >= slots.size() ||
          slots[static_cast<std::size_t>(i)])
        throw InputError(name + ": cell array 'index': " + what + " indices must be 0 to " +
                         std::to_string(items.size() - 1) + " once each; found " +
                         std::to_string(i));
      slots[static_cast<std::size_t>(i)] = std::move(item);
    }
    for (auto& s : slots) out.push_back(std::move(*s));
  };
  place(outlines, g.tunnels, "tunnel outline");
  place(fissures, g.fissures, "fissure");

  vtkAbstractArray* names_array = poly->GetFieldData()->GetAbstractArray("tunnel_names");
  if (names_array != nullptr) {
    auto* names = vtkStringArray::SafeDownCast(names_array);
    if (names == nullptr)
      throw InputError(name + ": field array 'tunnel_names' has type " +
                       vtk_type_name(names_array->GetDataType()) + ", expected string");
    if (names->GetNumberOfValues() != static_cast<vtkIdType>(g.tunnels.size()))
      throw InputError(name + ": field array 'tunnel_names' has " +
                       std::to_string(names->GetNumberOfValues()) + " names for " +
                       std::to_string(g.tunnels.size()) + " tunnel outlines");
    for (std::size_t t = 0; t < g.tunnels.size(); ++t)
      g.tunnels[t].name = names->GetValue(static_cast<vtkIdType>(t));
  } else {
    // Hand-made files (a polygon from CAD) carry no names.
    for (std::size_t t = 0; t < g.tunnels.size(); ++t)
      g.tunnels[t].name = "tunnel" + std::to_string(t + 1);
  }
  return g;
}

}  // namespace ikspes::io
