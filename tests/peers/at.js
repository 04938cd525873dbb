// Peer: node-ar-drone's AtCommandCreator builds the commands of
// tests/drone.rs::peer_commands, serialised with sequence numbers from 1.
// Usage: node at.js PACKAGE_DIR
var path = require('path');
var pkg = path.resolve(process.argv[2]);
var Creator = require(path.join(pkg, 'lib/control/AtCommandCreator.js'));
var c = new Creator();
var cmds = [c.ref({fly: true}), c.ref({fly: false}), c.ref({emergency: true})];
// node-ar-drone's aliases: right = +roll, back = +pitch, up = +gaz, clockwise = +yaw.
[0, 0.1, -0.1, 0.25, -0.5, 0.8, -0.8, 1, -1, 0.333, 1e-7, -0.999].forEach(function (x) {
  cmds.push(c.pcmd({right: x}));
  cmds.push(c.pcmd({back: x}));
  cmds.push(c.pcmd({up: x}));
  cmds.push(c.pcmd({clockwise: x}));
});
cmds.push(c.config('general:navdata_demo', 'TRUE'));
cmds.push(c.config('video:video_channel', '1'));
cmds.push(c.ctrl(5, 0));
cmds.push(c.ftrim());
process.stdout.write(cmds.map(function (cmd, k) { return cmd.serialize(k + 1); }).join(''));
