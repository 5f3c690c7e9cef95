"""The ray-traced references the lessons are judged against: the scene, SSAO's occlusion and the area light, their jobs, cache and routes, and the lesson figures' numbers."""
