description: everyry key of a mission ¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢
{ :uWmadesMcrix: 01ption.5}: