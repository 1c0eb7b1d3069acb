# losae-perception: stateless, scaled on CPU.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: losae-perception
  labels: {app.kubernetes.io/name: losae-perception, app.kubernetes.io/part-of: losae}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: losae-perception}
  template:
    metadata:
      labels: {app.kubernetes.io/name: losae-perception, app.kubernetes.io/part-of: losae}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9102"}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      containers:
        - name: perception
          image: losae
          args: ["perception"]
          ports:
            - {name: grpc, containerPort: 50052}
            - {name: metrics, containerPort: 9102}
          env:
            - {name: LOSAE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_TLS_KEY, value: /etc/losae/tls/tls.key}
            - {name: LOSAE_TLS_CLIENT_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_TLS_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_LABEL_MAP, value: /opt/losae/worlds/campus_farm.json}
          resources:
            requests: {cpu: "500m", memory: 512Mi}
            limits: {memory: 2Gi}
          readinessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            periodSeconds: 10
          livenessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            initialDelaySeconds: 20
            periodSeconds: 20
          securityContext: {allowPrivilegeEscalation: false, readOnlyRootFilesystem: false}
          volumeMounts:
            - {name: tls, mountPath: /etc/losae/tls, readOnly: true}

      volumes:
        - name: tls
          secret: {secretName: losae-tls}

---
apiVersion: v1
kind: Service
metadata:
  name: losae-perception
  labels: {app.kubernetes.io/name: losae-perception, app.kubernetes.io/part-of: losae}
spec:
  selector: {app.kubernetes.io/name: losae-perception}
  ports:
    - {name: grpc, port: 50052, targetPort: grpc}
    - {name: metrics, port: 9102, targetPort: metrics}
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: losae-perception
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: losae-perception}
  minReplicas: 1
  maxReplicas: 8
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
