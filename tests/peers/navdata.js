// Peer: node-ar-drone's parseNavdata on its own navdata.bin fixture, printed
// as JSON for tests/drone.rs. Usage: node navdata.js PACKAGE_DIR
var path = require('path');
var fs = require('fs');
var pkg = path.resolve(process.argv[2]);
var parse = require(path.join(pkg, 'lib/navdata/parseNavdata.js'));
var buf = fs.readFileSync(path.join(pkg, 'test/fixtures/navdata.bin'));
var n = parse(buf);
var states = Object.keys(n.droneState).filter(function (k) { return n.droneState[k]; });
// The raw state word and the option tags, read the way parseNavdata does.
var tags = [];
var at = 16;
while (at + 4 <= buf.length) {
  var tag = buf.readUInt16LE(at), size = buf.readUInt16LE(at + 2);
  if (tag === 0xffff) break;
  tags.push(tag);
  at += size;
}
var ids = {};
Object.keys(parse.OPTION_IDS).forEach(function (k) { ids[parse.OPTION_IDS[k]] = +k; });
var demo = n.demo;
function index(table, name) {
  return +Object.keys(table).filter(function (k) { return table[k] === name; })[0];
}
console.log(JSON.stringify({
  sequenceNumber: n.sequenceNumber,
  visionFlag: n.visionFlag,
  state: buf.readUInt32LE(4),
  states: states,
  tags: tags,
  demo: {
    controlState: index(parse.CONTROL_STATES, demo.controlState),
    flyState: index(parse.FLY_STATES, demo.flyState),
    batteryPercentage: demo.batteryPercentage,
    frontBackDegrees: demo.frontBackDegrees,
    leftRightDegrees: demo.leftRightDegrees,
    clockwiseDegrees: demo.clockwiseDegrees,
    altitude: demo.altitude,
    velocity: demo.velocity,
    frameIndex: demo.frameIndex
  },
  time: n.time,
  rawMeasures: n.rawMeasures,
  physMeasures: n.physMeasures,
  visionDetect: n.visionDetect
}));
