# Points the camera at every LoopFieldParticles under `root_path`, from the front, far enough back to
# hold their fields' boxes (as the scene turns them: the bake's z up).
extends Camera

export(NodePath) var root_path = NodePath("..")
export(float) var margin = 1.15

func _ready():
	var box = null
	for p in get_node(root_path).get_children():
		for c in p.get_children():
			if c.get("field") != null:
				var b = c.global_transform.xform(c.field.bounds())
				box = b if box == null else box.merge(b)
	if box == null:
		return
	var centre = box.position + 0.5 * box.size
	var half = 0.5 * max(box.size.y, box.size.x / get_viewport().size.aspect()) * margin
	translation = centre + Vector3(0, 0, half / tan(deg2rad(0.5 * fov)) + 0.5 * box.size.z)
	look_at(centre, Vector3.UP)
