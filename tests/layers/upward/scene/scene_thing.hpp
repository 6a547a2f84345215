#pragma once
// Fixture: a scene header the shading fixture wrongly includes.
