// Peer: node-ar-drone's client flies the emulator (tests/flight.rs::
// node_ar_drone_flies_the_emulator): take off, forward, camera switch,
// land. Prints what the client decoded as JSON.
// Usage: node fly.js PACKAGE_DIR NAVDATA_PORT VIDEO_PORT AT_PORT
var path = require('path');
var pkg = path.resolve(process.argv[2]);
var arDrone = require(pkg);
var ports = process.argv.slice(3, 6).map(Number);
var ip = '127.0.0.1';
var client = arDrone.createClient({
  ip: ip,
  udpControl: new arDrone.UdpControl({ip: ip, port: ports[2]}),
  udpNavdataStream: new arDrone.UdpNavdataStream({ip: ip, port: ports[0]}),
});
var seen = {navdata: 0, demo: 0, states: [], altitudeMax: 0, battery: null, videoBytes: 0, paveFrames: 0, events: []};
client.on('navdata', function (n) {
  seen.navdata++;
  if (n.demo) {
    seen.demo++;
    seen.battery = n.demo.batteryPercentage;
    seen.altitudeMax = Math.max(seen.altitudeMax, n.demo.altitudeMeters);
    if (seen.states.indexOf(n.demo.controlState) < 0) seen.states.push(n.demo.controlState);
  }
});
['takeoff', 'hovering', 'flying', 'landing', 'landed'].forEach(function (e) {
  client.on(e, function () { seen.events.push(e); });
});
var TcpVideoStream = arDrone.Client.TcpVideoStream;
var PaVEParser = require(path.join(pkg, 'lib/video/PaVEParser.js'));
var video = new TcpVideoStream({ip: ip, port: ports[1]});
var parser = new PaVEParser();
parser.on('data', function () { seen.paveFrames++; });
video.on('data', function (b) { seen.videoBytes += b.length; parser.write(b); });
video.connect(function (err) { if (err) { seen.videoError = String(err); } });
function done() {
  process.stdout.write(JSON.stringify(seen));
  process.exit(0);
}
// Each step waits for the drone's state, not for the clock: a loaded
// machine slows the emulator down.
setTimeout(done, 25000);
client.takeoff(function () {
  client.front(0.3);
  setTimeout(function () {
    client.stop();
    client.config('video:video_channel', '1');
    setTimeout(function () {
      client.land(function () { setTimeout(done, 300); });
    }, 2500);
  }, 1000);
});
