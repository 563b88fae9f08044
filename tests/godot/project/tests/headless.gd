# godot.headless: the addon loaded by the engine, its values equal to the C ABI's bit for bit, and
# its errors reported in the script. Run as `godot3-server --path PROJECT -s res://tests/headless.gd`.
# A runtime error in a -s script leaves the engine idling and a parse error exits 0, so the exit code
# starts at 1 and only a full pass sets it to 0 and prints PASS.
extends SceneTree

var failures = 0
var ran = false

func _init():
	OS.exit_code = 1

func check(ok, what):
	if not ok:
		failures += 1
		printerr("FAIL: ", what)

func read_floats(path, count):
	var f = File.new()
	if f.open(path, File.READ) != OK:
		return null
	var out = PoolRealArray()
	for i in range(count):
		out.append(f.get_float())
	f.close()
	return out

func run():
	var LoopField = load("res://addons/loopfield/loopfield.gdns")
	check(LoopField != null, "the NativeScript loads")
	var field = LoopField.new()
	check(field.sample(0.0, Vector3()) == null, "sample before open gives null")
	check(field.get_error().find("no field is open") >= 0, "and says so: " + field.get_error())
	check(field.open("res://data/asset.lfld") == 0, "open(res://data/asset.lfld): " + field.get_error())
	var K = field.frame_count()
	check(K >= 2, "frame_count " + str(K))
	check(field.fps() > 0.0, "fps")
	var info = field.info()
	check(info["frame_count"] == K and info["codec"] != "", "info: " + str(info))
	var box = field.bounds()
	check(box.size.x > 0.0 and box.size.y > 0.0 and box.size.z > 0.0, "bounds " + str(box))

	var coords = read_floats("res://data/points.bin", 3000)
	var points = PoolVector3Array()
	for i in range(1000):
		points.append(Vector3(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]))
	var f = File.new()
	f.open("res://data/times.bin", File.READ)
	var times = []
	for i in range(5):
		times.append(f.get_double())
	f.close()
	var expected = read_floats("res://data/expected.bin", 15000)
	var mismatches = 0
	for t in range(5):
		var got = field.sample_batch(times[t], points)
		check(got.size() == 1000, "sample_batch size at t = " + str(times[t]))
		for i in range(1000):
			var e = Vector3(expected[t * 3000 + 3 * i], expected[t * 3000 + 3 * i + 1], expected[t * 3000 + 3 * i + 2])
			if got[i] != e:
				mismatches += 1
			if i < 100 and field.sample(times[t], points[i]) != e:
				mismatches += 1
		# Seconds: t frames is t / fps seconds.
		check(field.sample_batch_seconds(times[t] / field.fps(), points)[7].distance_to(got[7]) < 1e-4, "seconds at " + str(times[t]))
	check(mismatches == 0, str(mismatches) + " values differ from the C ABI's")

	# Frame 1 through the player, in order and again after a jump: the C ABI's bytes.
	var dims = info["dims"]
	var voxels = int(dims.x * dims.y * dims.z)
	var frame1 = read_floats("res://data/frame1.bin", 3 * voxels)
	for k in [0, 1, 2, 1 + K, 1 - K]:
		var bytes = field.decode_frame(k)
		check(bytes.size() == 12 * voxels, "decode_frame(" + str(k) + ") size " + str(bytes.size()))
		if posmod(k, K) == 1:
			var buffer = StreamPeerBuffer.new()
			buffer.data_array = bytes
			var same = true
			for i in range(3 * voxels):
				if buffer.get_float() != frame1[i]:
					same = false
			check(same, "decode_frame(" + str(k) + ") is frame 1")

	# Errors reach the script; nothing crashes or hangs.
	var missing = LoopField.new()
	check(missing.open(ProjectSettings.globalize_path("res://data/no-such.lfld")) == 7, "a missing file is LF_ERROR_IO")
	check(missing.get_error().find("no-such.lfld") >= 0, "and names the file: " + missing.get_error())
	var corrupt = LoopField.new()
	check(corrupt.open("res://data/corrupt.lfld") == 8, "a corrupt asset is LF_ERROR_INVALID_ASSET: " + corrupt.get_error())
	check(field.sample("soon", Vector3()) == null, "a wrong argument gives null")
	check(field.get_error().find("expected (t: float, point: Vector3)") >= 0, "and says what was expected: " + field.get_error())
	check(field.sample_batch(0.0, [1, 2]).size() == 0, "a wrong batch gives an empty array")
	check(field.sample(NAN, Vector3()) == null, "a time that is not finite is refused: " + field.get_error())
	check(field.open(42) != 0, "open(42) is refused")
	print("checked ", 5 * 1100, " samples at times ", times, " on a loop of K = ", K)

func _idle(_delta):
	if ran:
		return false
	ran = true
	run()
	if failures == 0:
		OS.exit_code = 0
		print("PASS godot.headless")
	quit()
	return false
