%YAML:1.0
---sm:n
ea
%Y   - "AML 1.2
-a!"
   - ""
#  - :