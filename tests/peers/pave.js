// Peer: node-ar-drone's PaVEParser reads a stream written by our encoder
// and prints each frame's fields (payload as FNV-1a 64 hex).
// Usage: node pave.js PACKAGE_DIR STREAM.bin
var path = require('path');
var fs = require('fs');
var pkg = path.resolve(process.argv[2]);
var PaVEParser = require(path.join(pkg, 'lib/video/PaVEParser.js'));
function fnv(buf) {
  var h = 0xcbf29ce484222325n;
  for (var i = 0; i < buf.length; i++) {
    h ^= BigInt(buf[i]);
    h = (h * 0x100000001b3n) & 0xffffffffffffffffn;
  }
  return h.toString(16).padStart(16, '0');
}
var p = new PaVEParser();
var out = [];
p.on('data', function (f) {
  out.push({frame_number: f.frame_number, timestamp: f.timestamp, payload_size: f.payload_size,
            header_size: f.header_size, frame_type: f.frame_type, display_width: f.display_width,
            payload_fnv: fnv(f.payload)});
});
p.on('error', function (e) { console.error(e.message); process.exit(1); });
p.write(fs.readFileSync(process.argv[3]));
console.log(JSON.stringify(out));
