# bench_godot.sh's engine side: LoopField.sample_batch's points per second from GDScript, on the
# points capi_rate wrote, timed as it times lf_sample_batch (one warm-up call, then REPEATS calls).
extends SceneTree

func _idle(_delta):
	var n = int(OS.get_environment("LOOPFIELD_BENCH_POINTS"))
	var repeats = int(OS.get_environment("LOOPFIELD_BENCH_REPEATS"))
	var f = File.new()
	f.open(OS.get_environment("LOOPFIELD_BENCH_FILE"), File.READ)
	var points = PoolVector3Array()
	points.resize(n)
	for i in range(n):
		points[i] = Vector3(f.get_float(), f.get_float(), f.get_float())
	f.close()
	var field = load("res://addons/loopfield/loopfield.gdns").new()
	if field.open(OS.get_environment("LOOPFIELD_BENCH_ASSET")) != 0:
		printerr(field.get_error())
		quit()
		return false
	field.sample_batch(0.0, points)
	var t0 = OS.get_ticks_usec()
	for r in range(repeats):
		var out = field.sample_batch(0.37 * r, points)
	var seconds = (OS.get_ticks_usec() - t0) / 1e6
	print("RATE ", float(n) * repeats / seconds)
	quit()
	return false
